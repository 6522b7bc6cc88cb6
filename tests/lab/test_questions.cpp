// The question list: ids unique, every claim asked by some question, lookups
// that name what they cannot find.
#include <set>

#include <boost/test/unit_test.hpp>

#include <lookahead/lab/questions.hpp>

#include "../test_support.hpp"

using namespace lookahead::lab;
using lookahead::test::contains;
using lookahead::test::error_of;

BOOST_AUTO_TEST_SUITE(questions_list)

BOOST_AUTO_TEST_CASE(ids_are_unique_and_every_claim_is_asked) {
  std::set<std::string> qids, cids;
  for (const auto& q : questions()) {
    BOOST_TEST(qids.insert(q.id).second, q.id);
    BOOST_TEST(q.id == std::to_string(q.task) + "." + (q.number == "extra" ? "x" : q.number));
    BOOST_TEST(task_title(q.task).find("Task " + std::to_string(q.task)) == 0u);
    for (const auto& c : q.claims) BOOST_TEST(find_claim(c).id == c);
  }
  for (const auto& c : claims()) {
    BOOST_TEST(cids.insert(c.id).second, c.id);
    BOOST_TEST(!questions_of_claim(c.id).empty(), c.id);
    BOOST_TEST(!c.text.empty());
  }
  BOOST_TEST(questions_of_claim("dyna-n-plus-1").size() == 2u);  // 2.1 and 2.3
}

BOOST_AUTO_TEST_CASE(every_question_has_its_answer_with_a_formula) {
  // A formula is a relation: an equation, an update, a proportion or a bound.
  for (const auto& q : questions()) {
    BOOST_TEST_CONTEXT(q.id) {
      BOOST_TEST(q.answer.size() > 150u);
      BOOST_TEST((contains(q.answer, "=") || contains(q.answer, "←") || contains(q.answer, "∝") ||
                  contains(q.answer, "≤") || contains(q.answer, "O(")));
      BOOST_TEST(q.answer.back() == '.');
    }
  }
  BOOST_TEST(contains(find_question("1.5").answer, "√(Σ_b N(s, b)) / (1 + N(s, a))"));
  BOOST_TEST(contains(find_question("1.8").answer, "N(s, a)^(1/τ)"));
}

BOOST_AUTO_TEST_CASE(lookups_name_an_unknown_id) {
  BOOST_TEST(find_question("3.1").task == 3);
  BOOST_TEST(contains(error_of([] { find_question("4.1"); }), "unknown question id '4.1'"));
  BOOST_TEST(contains(error_of([] { find_claim("nope"); }), "unknown claim id 'nope'"));
}

BOOST_AUTO_TEST_SUITE_END()
