// Batch-1 inference and training steps reuse the layers' buffers: after a
// warm-up call at a batch size, forward and backward make no heap allocation.
// Counted by interposing malloc (Eigen allocates through malloc, not new),
// so the check is skipped under the sanitizers, which own malloc.
#include <boost/test/unit_test.hpp>

#include <cstddef>
#include <cstdlib>

#include <lookahead/rl/nn/mlp.hpp>

#include "nn_test_support.hpp"

#include "../../malloc_counter.hpp"

using namespace lookahead;
using namespace lookahead::nn;
using namespace lookahead::nn::test;

BOOST_AUTO_TEST_SUITE(rl_nn_allocations)

BOOST_AUTO_TEST_CASE(batch_one_does_not_allocate) {
#if LOOKAHEAD_COUNT_MALLOC
  Rng rng(5);
  Mlp mlp(make_mlp_spec({8, 64, 64, 8}, "relu", "none", true), 6);
  const Mat x = random_matrix(8, 1, rng);
  const Mat dy = random_matrix(8, 1, rng);
  const Vec v = x.col(0);
  mlp.forward(x);
  mlp.backward(dy);
  const std::size_t before = g_mallocs;
  double sink = 0.0;
  for (int i = 0; i < 100; ++i) {
    sink += mlp.forward(x)(0, 0);
    sink += mlp.forward(v)(1, 0);  // a Vec binds without a temporary matrix
    mlp.backward(dy);
  }
  const std::size_t allocations = g_mallocs - before;
  BOOST_TEST_MESSAGE("mallocs in 100 batch-1 forward x2 + backward: " << allocations);
  BOOST_TEST(allocations == 0u);
  BOOST_TEST(std::isfinite(sink));
  // The counter works: a new matrix is counted.
  const std::size_t probe = g_mallocs;
  const Mat m = Mat::Zero(50, 50);
  BOOST_TEST(g_mallocs > probe);
  BOOST_TEST(m.sum() == 0.0);
#else
  BOOST_TEST_MESSAGE("malloc counting skipped under the sanitizers");
  BOOST_TEST(LOOKAHEAD_COUNT_MALLOC == 0);
#endif
}

BOOST_AUTO_TEST_SUITE_END()
