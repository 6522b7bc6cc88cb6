#include <boost/test/unit_test.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <queue>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/random.hpp>

using lookahead::Environment;
using lookahead::Error;
using lookahead::FrozenLakeEnv;
using lookahead::FrozenLakeMap;
using lookahead::FrozenLakeOptions;
using lookahead::FrozenLakeTransition;
using lookahead::Rng;
using lookahead::Step;
using lookahead::TimeLimit;
using lookahead::Vec;

namespace {

const std::string kRef = LOOKAHEAD_REFERENCE_DIR;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  BOOST_REQUIRE_MESSAGE(in, "cannot open " << path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// A CSV file of the reference set: header line, then rows of fields.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream is(line);
  while (std::getline(is, field, ',')) out.push_back(field);
  return out;
}

Csv read_csv(const std::string& path, const std::string& expected_header) {
  std::istringstream in(read_text(path));
  Csv csv;
  std::string line;
  BOOST_REQUIRE(std::getline(in, line));
  BOOST_REQUIRE_EQUAL(line, expected_header);
  csv.header = split(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    csv.rows.push_back(split(line));
    BOOST_REQUIRE_EQUAL(csv.rows.back().size(), csv.header.size());
  }
  return csv;
}

double num(const std::string& s) {
  return std::stod(s);
}
int integer(const std::string& s) {
  return std::stoi(s);
}

Vec action(double a) {
  Vec v(1);
  v(0) = a;
  return v;
}

FrozenLakeOptions slippery(bool on) {
  FrozenLakeOptions o;
  o.slippery = on;
  return o;
}

// True when `e.what()` contains every one of `parts`.
auto message_has(std::vector<std::string> parts) {
  return [parts](const Error& e) {
    const std::string what = e.what();
    for (const auto& p : parts)
      if (what.find(p) == std::string::npos) {
        BOOST_TEST_MESSAGE("message '" << what << "' lacks '" << p << "'");
        return false;
      }
    return true;
  };
}

// Shortest action sequence from the start to a goal on a non-slippery lake,
// found by breadth-first search over the environment's own P table.
std::vector<int> shortest_path_actions(const FrozenLakeEnv& env) {
  const int n = env.num_states();
  std::vector<int> parent(static_cast<std::size_t>(n), -1);
  std::vector<int> via(static_cast<std::size_t>(n), -1);
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  std::queue<int> frontier;
  const int start = env.map().start_state();
  frontier.push(start);
  seen[static_cast<std::size_t>(start)] = true;
  int goal = -1;
  while (!frontier.empty() && goal < 0) {
    const int s = frontier.front();
    frontier.pop();
    if (env.map().at_state(s) == 'G') {
      goal = s;
      break;
    }
    if (env.map().is_terminal(s)) continue;
    for (int a = 0; a < env.num_actions(); ++a) {
      const auto& list = env.transitions(s, a);
      BOOST_REQUIRE_EQUAL(list.size(), 1u);
      const int next = list[0].next_state;
      if (seen[static_cast<std::size_t>(next)]) continue;
      seen[static_cast<std::size_t>(next)] = true;
      parent[static_cast<std::size_t>(next)] = s;
      via[static_cast<std::size_t>(next)] = a;
      frontier.push(next);
    }
  }
  std::vector<int> actions;
  if (goal < 0) return actions;
  for (int s = goal; s != start; s = parent[static_cast<std::size_t>(s)])
    actions.insert(actions.begin(), via[static_cast<std::size_t>(s)]);
  return actions;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(frozen_lake)

// ------------------------------------------------------------------ maps

BOOST_AUTO_TEST_CASE(named_maps_match_reference_files) {
  for (const std::string name : {"4x4", "8x8"}) {
    const std::string file = kRef + "/frozenlake_map_" + name + ".txt";
    const FrozenLakeMap m = FrozenLakeMap::named(name);
    BOOST_CHECK_EQUAL(m.text(), read_text(file));
    BOOST_CHECK_EQUAL(FrozenLakeMap::from_file(file).text(), m.text());
    BOOST_CHECK_EQUAL(m.start_state(), 0);
    BOOST_CHECK(m.has_path());
  }
  const FrozenLakeMap m4 = FrozenLakeMap::named("4x4");
  BOOST_CHECK_EQUAL(m4.rows(), 4);
  BOOST_CHECK_EQUAL(m4.cols(), 4);
  BOOST_CHECK_EQUAL(m4.num_states(), 16);
  const std::vector<std::string> expected4{"SFFF", "FHFH", "FFFH", "HFFG"};
  BOOST_CHECK(m4.lines() == expected4);
  BOOST_CHECK_EQUAL(m4.at(1, 1), 'H');
  BOOST_CHECK_EQUAL(m4.at_state(15), 'G');
  BOOST_CHECK(m4.is_terminal(5));
  BOOST_CHECK(m4.is_terminal(15));
  BOOST_CHECK(!m4.is_terminal(0));
  BOOST_CHECK(!m4.is_terminal(1));

  const std::vector<std::string> expected8{"SFFFFFFF", "FFFFFFFF", "FFFHFFFF", "FFFFFHFF",
                                           "FFFHFFFF", "FHHFFFHF", "FHFFHFHF", "FFFHFFFG"};
  BOOST_CHECK(FrozenLakeMap::named("8x8").lines() == expected8);
}

BOOST_AUTO_TEST_CASE(from_text_line_ends) {
  const std::string canonical = "SFF\nFHF\nFFG\n";
  BOOST_CHECK_EQUAL(FrozenLakeMap::from_text("SFF\nFHF\nFFG").text(), canonical);
  BOOST_CHECK_EQUAL(FrozenLakeMap::from_text("SFF\r\nFHF\r\nFFG\r\n").text(), canonical);
  BOOST_CHECK_EQUAL(FrozenLakeMap::from_text("SFF\r\nFHF\r\nFFG").text(), canonical);
  const FrozenLakeMap wide = FrozenLakeMap::from_text("FFSH\nGFFF\n");
  BOOST_CHECK_EQUAL(wide.rows(), 2);
  BOOST_CHECK_EQUAL(wide.cols(), 4);
  BOOST_CHECK_EQUAL(wide.start_state(), 2);
  BOOST_CHECK(wide.has_path());
}

BOOST_AUTO_TEST_CASE(malformed_maps_throw_naming_the_problem) {
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text(""), Error, message_has({"empty"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text("\n"), Error, message_has({"empty"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text("SFF\nFH\nFFG\n"), Error,
                        message_has({"rectangular", "row 1", "2", "3"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text("SFF\nFHF\n\nFFG\n"), Error,
                        message_has({"rectangular", "row 2", "0"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text("SFS\nFHF\nFFG\n"), Error,
                        message_has({"2 start"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text("FFF\nFHF\nFFG\n"), Error,
                        message_has({"0 start"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text("SFF\nFHF\nFFF\n"), Error,
                        message_has({"no goal"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text("SFF\nFXF\nFFG\n"), Error,
                        message_has({"'X'", "row 1", "col 1"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text("SFF\nFHf\nFFG\n"), Error,
                        message_has({"'f'", "row 1", "col 2"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text("SF F\nFHFF\n"), Error,
                        message_has({"' '", "row 0", "col 2"}));
}

BOOST_AUTO_TEST_CASE(from_file_and_named_errors) {
  const std::string missing = kRef + "/no_such_map.txt";
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_file(missing), Error, message_has({missing}));
  // A readable file with bad contents: the message names both the path and the problem.
  const std::string bad_file = kRef + "/frozenlake_P_4x4_slippery.csv";
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_file(bad_file), Error,
                        message_has({bad_file, "rectangular"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::named("16x16"), Error, message_has({"16x16", "4x4", "8x8"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_file(kRef), Error,
                        message_has({kRef, "is a directory"}));
}

BOOST_AUTO_TEST_CASE(maps_have_a_size_limit) {
  const int n = FrozenLakeMap::kMaxSide;
  auto square = [](int rows, int cols) {
    std::string text = "S" + std::string(static_cast<std::size_t>(cols - 1), 'F') + "\n";
    for (int r = 1; r < rows; ++r)
      text +=
          std::string(static_cast<std::size_t>(cols - 1), 'F') + (r == rows - 1 ? "G\n" : "F\n");
    return text;
  };
  BOOST_TEST(FrozenLakeMap::from_text(square(n, n)).num_states() == n * n);
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text(square(n + 1, 4)), Error,
                        message_has({"more than 256 rows"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::from_text(square(4, n + 1)), Error,
                        message_has({"257 cells", "256"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::random(n + 1, 0.8, 1), Error, message_has({"size = 257"}));
  // A clone (one per node of a tree search) has the same grid.
  const FrozenLakeEnv env(FrozenLakeMap::from_text(square(n, n)));
  const auto clone = env.clone();
  BOOST_TEST(static_cast<const FrozenLakeEnv&>(*clone).map().text() == env.map().text());
}

BOOST_AUTO_TEST_CASE(has_path_detects_blocked_maps) {
  BOOST_CHECK(!FrozenLakeMap::from_text("SFH\nFHF\nHFG\n").has_path());
  BOOST_CHECK(FrozenLakeMap::from_text("SFH\nFFF\nHFG\n").has_path());
  // A wall of holes with G behind it.
  BOOST_CHECK(!FrozenLakeMap::from_text("SFFF\nHHHH\nFFFG\n").has_path());
  // Any G counts, not only the bottom-right one.
  BOOST_CHECK(FrozenLakeMap::from_text("SGFF\nHHHH\nFFFG\n").has_path());
}

BOOST_AUTO_TEST_CASE(random_maps) {
  std::set<std::string> distinct;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const FrozenLakeMap m = FrozenLakeMap::random(8, 0.8, seed);
    BOOST_TEST_CONTEXT("seed " << seed) {
      BOOST_CHECK_EQUAL(m.rows(), 8);
      BOOST_CHECK_EQUAL(m.cols(), 8);
      BOOST_CHECK_EQUAL(m.at(0, 0), 'S');
      BOOST_CHECK_EQUAL(m.at(7, 7), 'G');
      BOOST_CHECK_EQUAL(m.start_state(), 0);
      BOOST_CHECK(m.has_path());
      int starts = 0, goals = 0;
      for (int s = 0; s < m.num_states(); ++s) {
        starts += m.at_state(s) == 'S';
        goals += m.at_state(s) == 'G';
      }
      BOOST_CHECK_EQUAL(starts, 1);
      BOOST_CHECK_EQUAL(goals, 1);
      // Independently of has_path: a non-slippery BFS reaches G.
      const FrozenLakeEnv env(m, slippery(false));
      BOOST_CHECK(!shortest_path_actions(env).empty());
      // Same seed, same map; the text form parses back to the same map.
      BOOST_CHECK_EQUAL(FrozenLakeMap::random(8, 0.8, seed).text(), m.text());
      BOOST_CHECK_EQUAL(FrozenLakeMap::from_text(m.text()).text(), m.text());
      distinct.insert(m.text());
    }
  }
  BOOST_CHECK_GT(distinct.size(), 15u);
  // p is honoured: about 20% holes over many cells.
  const FrozenLakeMap big = FrozenLakeMap::random(100, 0.8, 7);
  int holes = 0;
  for (int s = 0; s < big.num_states(); ++s) holes += big.at_state(s) == 'H';
  BOOST_CHECK_CLOSE_FRACTION(holes / 10000.0, 0.2, 0.1);
  // p = 1: all frozen.
  BOOST_CHECK_EQUAL(FrozenLakeMap::random(3, 1.0, 0).text(), "SFF\nFFF\nFFG\n");
}

BOOST_AUTO_TEST_CASE(random_map_bad_arguments) {
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::random(8, 0.0, 1), Error, message_has({"p = 0", "too low"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::random(8, 0.05, 1), Error, message_has({"too low"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::random(1, 0.8, 1), Error, message_has({"size = 1"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::random(8, 1.5, 1), Error, message_has({"p = 1.5"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::random(8, -0.1, 1), Error, message_has({"p = -0.1"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeMap::random(8, std::nan(""), 1), Error, message_has({"p = nan"}));
}

// ------------------------------------------------------------- P tables

BOOST_AUTO_TEST_CASE(transition_tables_match_gymnasium) {
  struct Case {
    std::string tag;
    FrozenLakeMap map;
  };
  const std::vector<Case> cases{
      {"4x4", FrozenLakeMap::named("4x4")},
      {"8x8", FrozenLakeMap::named("8x8")},
      {"random8_seed42",
       FrozenLakeMap::from_file(kRef + "/frozenlake_map_random8_p0.8_seed42.txt")}};
  const std::map<std::string, std::size_t> expected_rows{
      // 3 entries per (s, a) off the absorbing cells, 1 on them (8x8: 11, random8: 12).
      {"4x4_slippery", 152},
      {"4x4_nonslippery", 64},
      {"8x8_slippery", 680},
      {"8x8_nonslippery", 256},
      {"random8_seed42_slippery", 672},
      {"random8_seed42_nonslippery", 256}};
  for (const auto& c : cases) {
    for (const bool slip : {true, false}) {
      const std::string tag = c.tag + (slip ? "_slippery" : "_nonslippery");
      BOOST_TEST_CONTEXT(tag) {
        const Csv csv = read_csv(kRef + "/frozenlake_P_" + tag + ".csv",
                                 "state,action,prob,next_state,reward,terminated");
        BOOST_CHECK_EQUAL(csv.rows.size(), expected_rows.at(tag));
        const FrozenLakeEnv env(c.map, slippery(slip));
        std::size_t row = 0;
        for (int s = 0; s < env.num_states(); ++s) {
          for (int a = 0; a < 4; ++a) {
            const auto& list = env.transitions(s, a);
            BOOST_CHECK_EQUAL(list.size(), (slip && !c.map.is_terminal(s)) ? 3u : 1u);
            for (std::size_t i = 0; i < list.size(); ++i, ++row) {
              BOOST_REQUIRE_LT(row, csv.rows.size());
              const auto& f = csv.rows[row];
              BOOST_TEST_CONTEXT("s " << s << " a " << a << " entry " << i) {
                BOOST_REQUIRE_EQUAL(integer(f[0]), s);
                BOOST_REQUIRE_EQUAL(integer(f[1]), a);
                BOOST_CHECK(list[i].prob == num(f[2]));  // exact, not within a tolerance
                BOOST_CHECK_EQUAL(list[i].next_state, integer(f[3]));
                BOOST_CHECK_EQUAL(list[i].reward, num(f[4]));
                BOOST_CHECK_EQUAL(list[i].terminated, integer(f[5]) != 0);
              }
            }
          }
        }
        BOOST_CHECK_EQUAL(row, csv.rows.size());
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(slippery_probabilities_are_gymnasiums_doubles) {
  const FrozenLakeEnv env(FrozenLakeMap::named("4x4"));
  const auto& list = env.transitions(6, 1);  // a frozen cell
  BOOST_REQUIRE_EQUAL(list.size(), 3u);
  BOOST_CHECK(list[0].prob == 0.33333333333333337);
  BOOST_CHECK(list[1].prob == 1.0 / 3.0);
  BOOST_CHECK(list[0].prob == std::nextafter(1.0 / 3.0, 1.0));
  BOOST_CHECK(list[0].prob + list[1].prob + list[2].prob == 1.0);
  // Directions (a-1)%4, a, (a+1)%4 = LEFT, DOWN, RIGHT from state 6 (row 1, col 2).
  BOOST_CHECK_EQUAL(list[0].next_state, 5);
  BOOST_CHECK_EQUAL(list[1].next_state, 10);
  BOOST_CHECK_EQUAL(list[2].next_state, 7);
  BOOST_CHECK(list[0].terminated && !list[1].terminated && list[2].terminated);
  // Action LEFT wraps to UP for (a-1)%4.
  const auto& left = env.transitions(6, 0);
  BOOST_CHECK_EQUAL(left[0].next_state, 2);   // UP
  BOOST_CHECK_EQUAL(left[1].next_state, 5);   // LEFT
  BOOST_CHECK_EQUAL(left[2].next_state, 10);  // DOWN
  BOOST_CHECK_THROW(env.transitions(16, 0), Error);
  BOOST_CHECK_THROW(env.transitions(-1, 0), Error);
  BOOST_CHECK_THROW(env.transitions(0, 4), Error);
}

BOOST_AUTO_TEST_CASE(options_success_rate_and_reward_schedule) {
  FrozenLakeOptions o;
  o.success_rate = 0.8;
  o.reward_schedule = {10.0, -1.0, -0.01};
  const FrozenLakeEnv env(FrozenLakeMap::named("4x4"), o);
  const auto& list = env.transitions(14, 2);  // RIGHT from 14 into the goal
  BOOST_REQUIRE_EQUAL(list.size(), 3u);
  BOOST_CHECK(list[0].prob == (1.0 - 0.8) / 2.0);
  BOOST_CHECK(list[1].prob == 0.8);
  BOOST_CHECK_EQUAL(list[1].next_state, 15);
  BOOST_CHECK_EQUAL(list[1].reward, 10.0);
  BOOST_CHECK_EQUAL(list[0].next_state, 14);  // DOWN at the bottom edge: stays, frozen
  BOOST_CHECK_EQUAL(list[0].reward, -0.01);
  BOOST_CHECK(!list[0].terminated);
  BOOST_CHECK_EQUAL(list[2].next_state, 10);  // UP: frozen
  BOOST_CHECK_EQUAL(list[2].reward, -0.01);
  const auto& into_hole = env.transitions(4, 2);  // RIGHT from 4 into hole 5
  BOOST_CHECK_EQUAL(into_hole[1].next_state, 5);
  BOOST_CHECK_EQUAL(into_hole[1].reward, -1.0);
  BOOST_CHECK(into_hole[1].terminated);
  // Absorbing states give reward 0 whatever the schedule.
  for (const int s : {5, 15}) {
    const auto& loop = env.transitions(s, 1);
    BOOST_REQUIRE_EQUAL(loop.size(), 1u);
    BOOST_CHECK_EQUAL(loop[0].prob, 1.0);
    BOOST_CHECK_EQUAL(loop[0].next_state, s);
    BOOST_CHECK_EQUAL(loop[0].reward, 0.0);
    BOOST_CHECK(loop[0].terminated);
  }

  // success_rate = 1 while slippery: entries (0, 1, 0); a draw of 0 must pick the
  // middle one because the cumsum test is strict.
  FrozenLakeOptions sure;
  sure.success_rate = 1.0;
  FrozenLakeEnv det(FrozenLakeMap::named("4x4"), sure);
  det.reset(0);
  const Step s = det.step_with_uniform(2, 0.0);
  BOOST_CHECK_EQUAL(det.current_state(), 1);
  BOOST_CHECK_EQUAL(det.last_prob(), 1.0);
  BOOST_CHECK_EQUAL(s.observation(0), 1.0);
}

BOOST_AUTO_TEST_CASE(options_validation) {
  FrozenLakeOptions o;
  BOOST_CHECK_NO_THROW(o.validate());
  o.success_rate = 1.5;
  BOOST_CHECK_EXCEPTION(o.validate(), Error, message_has({"success_rate", "1.5"}));
  BOOST_CHECK_EXCEPTION(FrozenLakeEnv(FrozenLakeMap::named("4x4"), o), Error,
                        message_has({"success_rate", "1.5"}));
  o.success_rate = -0.25;
  BOOST_CHECK_EXCEPTION(o.validate(), Error, message_has({"success_rate", "-0.25"}));
  o.success_rate = std::nan("");
  BOOST_CHECK_EXCEPTION(o.validate(), Error, message_has({"success_rate", "nan"}));
  o.success_rate = 0.0;
  BOOST_CHECK_NO_THROW(o.validate());
  o.reward_schedule[1] = std::numeric_limits<double>::infinity();
  BOOST_CHECK_EXCEPTION(o.validate(), Error, message_has({"reward_schedule[1]", "inf"}));
}

// --------------------------------------------------------- trajectories

BOOST_AUTO_TEST_CASE(reference_trajectories_replay_exactly) {
  struct Case {
    std::string file;
    bool slippery;
    std::uint64_t seed;
    bool ends_terminated;
  };
  const std::vector<Case> cases{{"4x4_nonslippery_to_goal", false, 0, true},
                                {"4x4_nonslippery_truncation", false, 0, false},
                                {"4x4_slippery_seed0_left", true, 0, true},
                                {"4x4_slippery_seed1_goal", true, 1, true},
                                {"4x4_slippery_seed2_truncation", true, 2, false}};
  constexpr int kLimit = 100;  // FrozenLake-v1's TimeLimit
  for (const auto& c : cases) {
    BOOST_TEST_CONTEXT(c.file) {
      const Csv csv = read_csv(kRef + "/frozenlake_traj_" + c.file + ".csv",
                               "step,state,action,reward,terminated,truncated,prob,uniform");
      BOOST_REQUIRE_GE(csv.rows.size(), 2u);
      FrozenLakeEnv env(FrozenLakeMap::named("4x4"), slippery(c.slippery));
      const Vec obs = env.reset(c.seed);
      const auto& r0 = csv.rows[0];
      BOOST_CHECK_EQUAL(integer(r0[0]), 0);
      BOOST_CHECK_EQUAL(obs.size(), 1);
      BOOST_CHECK_EQUAL(obs(0), num(r0[1]));
      BOOST_CHECK(env.last_prob() == num(r0[6]));
      // Our reset draws from our own generator, not PCG64: only its range is comparable.
      BOOST_CHECK(env.last_uniform() >= 0.0 && env.last_uniform() < 1.0);
      for (std::size_t k = 1; k < csv.rows.size(); ++k) {
        const auto& r = csv.rows[k];
        BOOST_TEST_CONTEXT("step " << k) {
          BOOST_REQUIRE_EQUAL(integer(r[0]), static_cast<int>(k));
          const double u = num(r[7]);
          const Step st = env.step_with_uniform(integer(r[2]), u);
          const bool truncated = env.elapsed_steps() >= kLimit;
          BOOST_CHECK_EQUAL(env.elapsed_steps(), static_cast<int>(k));
          BOOST_CHECK_EQUAL(env.current_state(), integer(r[1]));
          BOOST_CHECK_EQUAL(st.observation(0), num(r[1]));
          BOOST_CHECK_EQUAL(st.reward, num(r[3]));
          BOOST_CHECK_EQUAL(st.terminated, integer(r[4]) != 0);
          BOOST_CHECK(!st.truncated);  // the bare env never truncates
          BOOST_CHECK_EQUAL(truncated, integer(r[5]) != 0);
          BOOST_CHECK(env.last_prob() == num(r[6]));
          BOOST_CHECK(env.last_uniform() == u);
          // Every row but the last continues the episode.
          const bool last = k + 1 == csv.rows.size();
          BOOST_CHECK_EQUAL(st.terminated || truncated, last);
        }
      }
      const auto& final_row = csv.rows.back();
      BOOST_CHECK_EQUAL(integer(final_row[4]) != 0, c.ends_terminated);
      BOOST_CHECK_EQUAL(integer(final_row[5]) != 0, !c.ends_terminated);
    }
  }
}

BOOST_AUTO_TEST_CASE(queued_uniforms_replay_slippery_runs_through_time_limit) {
  // The recorded draws queued into the env, then plain step() through the real
  // TimeLimit: the slippery runs, truncation at 100 included, come out exactly.
  for (const std::string file : {"4x4_slippery_seed1_goal", "4x4_slippery_seed2_truncation"}) {
    BOOST_TEST_CONTEXT(file) {
      const Csv csv = read_csv(kRef + "/frozenlake_traj_" + file + ".csv",
                               "step,state,action,reward,terminated,truncated,prob,uniform");
      auto owned = std::make_unique<FrozenLakeEnv>(FrozenLakeMap::named("4x4"), slippery(true));
      FrozenLakeEnv& lake = *owned;
      TimeLimit env(std::move(owned), 100);
      env.reset(0);
      std::vector<double> draws;
      for (std::size_t k = 1; k < csv.rows.size(); ++k) draws.push_back(num(csv.rows[k][7]));
      lake.queue_uniforms(draws);
      for (std::size_t k = 1; k < csv.rows.size(); ++k) {
        const auto& r = csv.rows[k];
        const Step st = env.step(action(integer(r[2])));
        BOOST_TEST_CONTEXT("step " << k) {
          BOOST_CHECK_EQUAL(lake.current_state(), integer(r[1]));
          BOOST_CHECK_EQUAL(st.reward, num(r[3]));
          BOOST_CHECK_EQUAL(st.terminated, integer(r[4]) != 0);
          BOOST_CHECK_EQUAL(st.truncated, integer(r[5]) != 0);
          BOOST_CHECK(lake.last_uniform() == num(r[7]));
        }
      }
    }
  }
  // Past the queue the generator takes over; reset clears the queue; bad draws are refused.
  FrozenLakeEnv a(FrozenLakeMap::named("4x4"), slippery(true));
  FrozenLakeEnv b(FrozenLakeMap::named("4x4"), slippery(true));
  a.reset(5);
  b.reset(5);
  a.queue_uniforms({0.5});
  a.step(action(lookahead::kDown));
  BOOST_CHECK(a.last_uniform() == 0.5);
  b.step(action(lookahead::kDown));
  a.step(action(lookahead::kDown));
  // The queue used no generator draw: a's first generated draw is b's first.
  BOOST_CHECK(a.last_uniform() == b.last_uniform());
  a.queue_uniforms({0.25});
  a.reset(5);
  b.reset(5);
  a.step(action(lookahead::kRight));
  b.step(action(lookahead::kRight));
  BOOST_CHECK(a.last_uniform() == b.last_uniform());
  BOOST_CHECK_THROW(a.queue_uniforms({0.1, 1.0}), Error);
  BOOST_CHECK_THROW(a.queue_uniforms({std::nan("")}), Error);
}

BOOST_AUTO_TEST_CASE(nonslippery_trajectories_through_time_limit) {
  // Non-slippery, so the generator's draws do not matter and plain step() through
  // the real TimeLimit wrapper must reproduce the files, truncation included.
  for (const std::string file : {"4x4_nonslippery_truncation", "4x4_nonslippery_to_goal"}) {
    BOOST_TEST_CONTEXT(file) {
      const Csv csv = read_csv(kRef + "/frozenlake_traj_" + file + ".csv",
                               "step,state,action,reward,terminated,truncated,prob,uniform");
      TimeLimit env(std::make_unique<FrozenLakeEnv>(FrozenLakeMap::named("4x4"), slippery(false)),
                    100);
      BOOST_CHECK_EQUAL(env.reset(0)(0), num(csv.rows[0][1]));
      for (std::size_t k = 1; k < csv.rows.size(); ++k) {
        const auto& r = csv.rows[k];
        BOOST_TEST_CONTEXT("step " << k) {
          const Step st = env.step(action(num(r[2])));
          BOOST_CHECK_EQUAL(st.observation(0), num(r[1]));
          BOOST_CHECK_EQUAL(st.reward, num(r[3]));
          BOOST_CHECK_EQUAL(st.terminated, integer(r[4]) != 0);
          BOOST_CHECK_EQUAL(st.truncated, integer(r[5]) != 0);
          BOOST_CHECK_EQUAL(env.elapsed_steps(), static_cast<int>(k));
        }
      }
    }
  }
  // The truncation file really is 100 steps long and ends truncated.
  const Csv csv = read_csv(kRef + "/frozenlake_traj_4x4_nonslippery_truncation.csv",
                           "step,state,action,reward,terminated,truncated,prob,uniform");
  BOOST_CHECK_EQUAL(csv.rows.size(), 101u);
  BOOST_CHECK_EQUAL(csv.rows.back()[5], "1");
}

BOOST_AUTO_TEST_CASE(time_limit_truncates_at_100_on_8x8) {
  // FrozenLake-v1 registers 100 steps even with the 8x8 map; LEFT from S stays put.
  TimeLimit env(std::make_unique<FrozenLakeEnv>(FrozenLakeMap::named("8x8"), slippery(false)), 100);
  env.reset(3);
  for (int k = 1; k <= 100; ++k) {
    const Step st = env.step(action(0));
    BOOST_CHECK_EQUAL(st.truncated, k == 100);
    BOOST_CHECK(!st.terminated);
    BOOST_CHECK_EQUAL(st.observation(0), 0.0);
  }
  BOOST_CHECK_EQUAL(env.inner().elapsed_steps(), 100);
}

// ------------------------------------------------------------ planning facts

BOOST_AUTO_TEST_CASE(shortest_paths_reach_the_goal) {
  for (const auto& [name, length] :
       std::vector<std::pair<std::string, std::size_t>>{{"4x4", 6}, {"8x8", 14}}) {
    BOOST_TEST_CONTEXT(name) {
      const FrozenLakeMap map = FrozenLakeMap::named(name);
      const FrozenLakeEnv model(map, slippery(false));
      const std::vector<int> plan = shortest_path_actions(model);
      BOOST_CHECK_EQUAL(plan.size(), length);

      TimeLimit env(std::make_unique<FrozenLakeEnv>(map, slippery(false)), 100);
      env.reset(0);
      double total = 0.0;
      for (std::size_t i = 0; i < plan.size(); ++i) {
        const Step st = env.step(action(plan[i]));
        total += st.reward;
        const bool last = i + 1 == plan.size();
        BOOST_CHECK_EQUAL(st.terminated, last);
        BOOST_CHECK_EQUAL(st.reward, last ? 1.0 : 0.0);
        BOOST_CHECK(!st.truncated);
      }
      BOOST_CHECK_EQUAL(total, 1.0);
      BOOST_CHECK_EQUAL(env.state()(0), map.num_states() - 1.0);
      BOOST_CHECK_EQUAL(map.at_state(static_cast<int>(env.state()(0))), 'G');
    }
  }
}

BOOST_AUTO_TEST_CASE(terminal_states_self_loop) {
  FrozenLakeEnv env(FrozenLakeMap::named("4x4"));
  env.reset(0);
  env.set_state(action(5));  // a hole
  for (int a = 0; a < 4; ++a) {
    const Step st = env.step(action(a));
    BOOST_CHECK_EQUAL(st.observation(0), 5.0);
    BOOST_CHECK_EQUAL(st.reward, 0.0);
    BOOST_CHECK(st.terminated);
    BOOST_CHECK_EQUAL(env.last_prob(), 1.0);
  }
  env.set_state(action(15));  // the goal: reward is not paid again
  const Step st = env.step(action(2));
  BOOST_CHECK_EQUAL(st.observation(0), 15.0);
  BOOST_CHECK_EQUAL(st.reward, 0.0);
  BOOST_CHECK(st.terminated);
}

// ---------------------------------------------------------------- sampling

BOOST_AUTO_TEST_CASE(slippery_frequencies_match_P) {
  constexpr int kDraws = 30000;
  for (const int a : {2, 0}) {  // RIGHT: three distinct cells; LEFT: duplicates at the corner
    BOOST_TEST_CONTEXT("action " << a) {
      FrozenLakeEnv env(FrozenLakeMap::named("4x4"));
      env.reset(12345);
      std::map<int, int> counts;
      std::map<int, double> probs;
      for (const auto& t : env.transitions(0, a)) probs[t.next_state] += t.prob;
      for (int i = 0; i < kDraws; ++i) {
        env.set_state(action(0));
        const Step st = env.step(action(a));
        ++counts[static_cast<int>(st.observation(0))];
        BOOST_REQUIRE(probs.count(static_cast<int>(st.observation(0))));
      }
      BOOST_CHECK_EQUAL(counts.size(), probs.size());
      for (const auto& [s, p] : probs)
        BOOST_CHECK_SMALL(counts[s] / static_cast<double>(kDraws) - p, 0.01);
    }
  }
}

BOOST_AUTO_TEST_CASE(step_with_uniform_picks_by_strict_cumsum) {
  FrozenLakeEnv env(FrozenLakeMap::named("4x4"));
  env.reset(0);
  // P[0][RIGHT] = (DOWN -> 4, RIGHT -> 1, UP -> 0); cumsum (1/3+ulp, 2/3, 1).
  const double c0 = env.transitions(0, 2)[0].prob;
  const double c1 = c0 + env.transitions(0, 2)[1].prob;
  const std::vector<std::pair<double, int>> cases{{0.0, 4}, {std::nextafter(c0, 0.0), 4},
                                                  {c0, 1},  {std::nextafter(c1, 0.0), 1},
                                                  {c1, 0},  {std::nextafter(1.0, 0.0), 0}};
  for (const auto& [u, expected] : cases) {
    env.set_state(action(0));
    env.step_with_uniform(2, u);
    BOOST_CHECK_EQUAL(env.current_state(), expected);
    BOOST_CHECK(env.last_uniform() == u);
  }
  BOOST_CHECK_THROW(env.step_with_uniform(2, 1.0), Error);
  BOOST_CHECK_THROW(env.step_with_uniform(2, -0.1), Error);
  BOOST_CHECK_THROW(env.step_with_uniform(2, std::nan("")), Error);
  BOOST_CHECK_THROW(env.step_with_uniform(4, 0.5), Error);
  BOOST_CHECK_THROW(env.step_with_uniform(-1, 0.5), Error);
  FrozenLakeEnv fresh(FrozenLakeMap::named("4x4"));
  BOOST_CHECK_EXCEPTION(fresh.step_with_uniform(2, 0.5), Error, message_has({"reset"}));
}

BOOST_AUTO_TEST_CASE(seeded_determinism_and_clone) {
  auto run = [](FrozenLakeEnv& env, std::uint64_t action_seed, int steps) {
    Rng pick(action_seed);
    std::vector<double> trace;
    for (int i = 0; i < steps; ++i) {
      const Step st = env.step(action(static_cast<double>(pick.below(4))));
      trace.push_back(st.observation(0));
      trace.push_back(st.reward);
      trace.push_back(st.terminated);
      trace.push_back(env.last_prob());
      trace.push_back(env.last_uniform());
      if (st.terminated) env.set_state(action(0));
    }
    return trace;
  };
  const FrozenLakeMap map = FrozenLakeMap::named("8x8");
  FrozenLakeEnv a(map), b(map), c(map);
  a.reset(99);
  b.reset(99);
  c.reset(100);
  BOOST_CHECK(a.last_uniform() == b.last_uniform());
  const auto ta = run(a, 5, 300);
  const auto tb = run(b, 5, 300);
  const auto tc = run(c, 5, 300);
  BOOST_CHECK(ta == tb);
  BOOST_CHECK(ta != tc);

  // A clone taken mid-episode continues exactly as the original does.
  const std::unique_ptr<Environment> copy = a.clone();
  auto* fl = dynamic_cast<FrozenLakeEnv*>(copy.get());
  BOOST_REQUIRE(fl != nullptr);
  BOOST_CHECK_EQUAL(fl->current_state(), a.current_state());
  BOOST_CHECK_EQUAL(fl->elapsed_steps(), a.elapsed_steps());
  const auto after_a = run(a, 6, 200);
  const auto after_copy = run(*fl, 6, 200);
  BOOST_CHECK(after_a == after_copy);
  // The clone is independent: stepping it further does not move the original.
  const int before = a.current_state();
  run(*fl, 7, 50);
  BOOST_CHECK_EQUAL(a.current_state(), before);

  // reset(seed) reseeds and consumes exactly one draw (Gymnasium's start-state
  // sample), so the first step uses the second number of Rng(seed).
  Rng expected(42);
  FrozenLakeEnv d(map);
  d.reset(42);
  BOOST_CHECK(d.last_uniform() == expected.uniform());
  d.step(action(1));
  BOOST_CHECK(d.last_uniform() == expected.uniform());
  d.step(action(1));
  BOOST_CHECK(d.last_uniform() == expected.uniform());

  // A reset with the same seed restarts the same stream.
  a.reset(99);
  BOOST_CHECK(run(a, 5, 300) == ta);
  BOOST_CHECK_EQUAL(a.elapsed_steps(), 300);
}

// ------------------------------------------------------------- bad input

BOOST_AUTO_TEST_CASE(bad_actions_and_states) {
  FrozenLakeEnv env(FrozenLakeMap::named("4x4"));
  BOOST_CHECK_EXCEPTION(env.step(action(1)), Error, message_has({"reset"}));
  BOOST_CHECK(env.reset(0)(0) == 0.0);
  BOOST_CHECK_EQUAL(env.elapsed_steps(), 0);
  for (const double bad : {std::nan(""), 4.0, -1.0, 1.5, std::numeric_limits<double>::infinity()})
    BOOST_CHECK_EXCEPTION(env.step(action(bad)), Error, message_has({"FrozenLake-v1"}));
  BOOST_CHECK_EXCEPTION(env.step(Vec::Zero(2)), Error, message_has({"FrozenLake-v1", "2"}));
  BOOST_CHECK_EXCEPTION(env.step(Vec()), Error, message_has({"FrozenLake-v1"}));
  // Rejected actions neither move the agent nor count as steps.
  BOOST_CHECK_EQUAL(env.current_state(), 0);
  BOOST_CHECK_EQUAL(env.elapsed_steps(), 0);

  BOOST_CHECK_EXCEPTION(env.set_state(action(16)), Error, message_has({"16"}));
  BOOST_CHECK_EXCEPTION(env.set_state(action(-1)), Error, message_has({"-1"}));
  BOOST_CHECK_EXCEPTION(env.set_state(action(2.5)), Error, message_has({"2.5"}));
  BOOST_CHECK_EXCEPTION(env.set_state(action(std::nan(""))), Error, message_has({"nan"}));
  BOOST_CHECK_EXCEPTION(env.set_state(Vec::Zero(2)), Error, message_has({"2"}));
  env.set_state(action(14));
  BOOST_CHECK_EQUAL(env.state()(0), 14.0);
  BOOST_CHECK_EQUAL(env.observation()(0), 14.0);
  BOOST_CHECK_EQUAL(env.current_state(), 14);

  // Interface facts other modules rely on.
  BOOST_CHECK(env.action_space().is_discrete());
  BOOST_CHECK_EQUAL(env.action_space().n, 4);
  BOOST_CHECK_EQUAL(env.observation_dim(), 1);
  BOOST_CHECK_EQUAL(env.name(), "FrozenLake-v1");
  BOOST_CHECK_EQUAL(env.num_actions(), 4);
  BOOST_CHECK_EQUAL(env.num_states(), 16);
}

BOOST_AUTO_TEST_SUITE_END()
