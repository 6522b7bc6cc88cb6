// MuZero self-play in rounds: actors playing a round's episodes (as bytes,
// as they would on MPI ranks) give the trainer's own run bit for bit, also in
// lockstep groups of batched self-play; runs in rounds resume exactly; the
// round size and the batch are part of a checkpoint's configuration; round
// and trajectory bytes decode exactly and damage is an error.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <lookahead/rl/muzero/trainer.hpp>

#include "trainer_test_support.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;
namespace fs = std::filesystem;

BOOST_AUTO_TEST_SUITE(muzero_selfplay)

BOOST_AUTO_TEST_CASE(rounds_played_by_actors_equal_rounds_played_by_the_trainer) {
  // Rounds of 3 episodes: a trainer that plays them itself, and one whose
  // rounds go (as bytes, as they would to MPI ranks) to two actors taking
  // alternate episodes, give the same run bit for bit.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.episodes_per_round = 3;
  Trainer self(*env, o);
  self.run();
  SelfPlayActor a(*env, o), b(*env, o);
  std::size_t bytes = 0;
  Trainer dealt(*env, o);
  dealt.set_round_player([&](const Vec& w, const std::vector<EpisodeOrder>& orders) {
    std::vector<EpisodeOrder> even, odd;
    for (std::size_t j = 0; j < orders.size(); ++j) (j % 2 ? odd : even).push_back(orders[j]);
    Vec wa, wb;
    std::vector<EpisodeOrder> ea, eb;
    decode_round(encode_round(w, even), wa, ea);
    decode_round(encode_round(w, odd), wb, eb);
    const std::string ra = encode_trajectories(a.play(wa, ea));
    const std::string rb = encode_trajectories(b.play(wb, eb));
    bytes += ra.size() + rb.size();
    const auto ta = decode_trajectories(ra), tb = decode_trajectories(rb);
    std::vector<Trajectory> out;
    for (std::size_t j = 0; j < orders.size(); ++j) out.push_back(j % 2 ? tb[j / 2] : ta[j / 2]);
    return out;
  });
  dealt.run();
  BOOST_TEST(bytes > 0u);
  BOOST_TEST(dealt.summary().env_steps == self.summary().env_steps);
  BOOST_TEST(dealt.summary().training_steps == self.summary().training_steps);
  check_same_run(dealt, self);
  // Training happens once per round: only every third row has losses.
  for (std::size_t i = 0; i + 1 < self.log().size(); ++i)
    BOOST_TEST(std::isnan(self.log()[i].loss_total) == (i % 3 != 2), "log row " << i);

  // Rounds change the run (training waits for the round), and the round size
  // is part of the configuration a checkpoint must match.
  Trainer serial(*env, tiny_options());
  serial.run();
  BOOST_TEST((serial.networks().all_parameters() - self.networks().all_parameters())
                 .cwiseAbs()
                 .maxCoeff() > 0.0);
}

BOOST_AUTO_TEST_CASE(resume_in_rounds_is_exact_and_the_round_size_must_match) {
  const auto env = cartpole();
  const fs::path dir = temp_dir("resume_rounds");
  TrainerOptions o = tiny_options();
  o.episodes_per_round = 4;
  o.checkpoint_interval_episodes = 3;  // not a multiple: saved at the round after
  check_exact_resume(*env, o, dir, [](const Trainer&, const Trainer&) {});
  TrainerOptions other = o;
  other.episodes_per_round = 2;
  const std::string mismatch = load_error(*env, other, dir);
  BOOST_TEST(mismatch.find("selfplay.episodes_per_round") != std::string::npos, mismatch);
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(batched_selfplay_deals_whole_groups_and_resumes_exactly) {
  // Rounds of 4 played in lockstep groups of 2: actors dealt whole groups
  // (as lookahead's MPI round player deals them) give the trainer's own run
  // bit for bit; the run resumes exactly; the group size is part of the
  // configuration a checkpoint must match.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.episodes_per_round = 4;
  o.selfplay_batch = 2;
  BOOST_TEST(o.selfplay_group() == 2);
  Trainer self(*env, o);
  self.run();
  SelfPlayActor a(*env, o), b(*env, o);
  Trainer dealt(*env, o);
  dealt.set_round_player([&](const Vec& w, const std::vector<EpisodeOrder>& orders) {
    std::vector<EpisodeOrder> first, second;
    for (std::size_t j = 0; j < orders.size(); ++j)
      ((j / 2) % 2 ? second : first).push_back(orders[j]);
    const auto ta = a.play(w, first), tb = b.play(w, second);
    std::vector<Trajectory> out;
    for (std::size_t j = 0; j < orders.size(); ++j) {
      const std::size_t slot = (j / 4) * 2 + j % 2;
      out.push_back((j / 2) % 2 ? tb[slot] : ta[slot]);
    }
    return out;
  });
  dealt.run();
  check_same_run(dealt, self);

  const fs::path dir = temp_dir("resume_batched");
  o.checkpoint_interval_episodes = 4;
  check_exact_resume(*env, o, dir, [](const Trainer&, const Trainer&) {});
  TrainerOptions other = o;
  other.selfplay_batch = 4;
  const std::string mismatch = load_error(*env, other, dir);
  BOOST_TEST(mismatch.find("selfplay.batch") != std::string::npos, mismatch);
  fs::remove_all(dir);

  // A group never exceeds the round; the batch is range-checked.
  other.episodes_per_round = 3;
  BOOST_TEST(other.selfplay_group() == 3);
  other.selfplay_batch = 0;
  BOOST_TEST(error_of([&] { other.validate(); }).find("selfplay_batch = 0") != std::string::npos);
  other.selfplay_batch = kMaxSelfPlayBatch + 1;
  BOOST_TEST(error_of([&] { other.validate(); }).find("selfplay_batch = 1025") !=
             std::string::npos);
}

BOOST_AUTO_TEST_CASE(round_bytes_decode_exactly_and_damage_is_an_error) {
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  SelfPlayActor actor(*env, o);
  Trainer t(*env, o);
  const Vec w = t.networks().all_parameters();
  const std::vector<EpisodeOrder> orders = {{5, 1.0}, {9, 0.25}};
  Vec w2;
  std::vector<EpisodeOrder> o2;
  decode_round(encode_round(w, orders), w2, o2);
  BOOST_TEST((w2 - w).cwiseAbs().maxCoeff() == 0.0);
  BOOST_REQUIRE_EQUAL(o2.size(), 2u);
  BOOST_TEST(o2[1].index == 9);
  BOOST_TEST(o2[1].temperature == 0.25);
  const std::vector<Trajectory> played = actor.play(w, orders);
  const std::string bytes = encode_trajectories(played);
  const std::vector<Trajectory> back = decode_trajectories(bytes);
  BOOST_REQUIRE_EQUAL(back.size(), 2u);
  BOOST_TEST(back[1].actions == played[1].actions, boost::test_tools::per_element());
  BOOST_TEST(back[1].root_values == played[1].root_values, boost::test_tools::per_element());
  BOOST_TEST(back[1].final_value == played[1].final_value);
  BOOST_TEST(error_of([&] { decode_trajectories(bytes.substr(0, bytes.size() - 3)); }) != "");
  BOOST_TEST(error_of([&] { decode_trajectories("not bytes of trajectories"); }) != "");
  BOOST_TEST(error_of([&] { actor.play(Vec::Zero(3), orders); }).find("3 weights") !=
             std::string::npos);
  TrainerOptions bad = o;
  bad.episodes_per_round = 0;
  BOOST_TEST(error_of([&] { bad.validate(); }).find("episodes_per_round") != std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()
