#include <boost/test/unit_test.hpp>

#include <memory>
#include <string>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/maze.hpp>

#include "../test_support.hpp"

using lookahead::Error;
using lookahead::GridMaze;
using lookahead::GridMazeEnv;
using lookahead::make_maze;
using lookahead::MazeWallChange;
using lookahead::Step;
using lookahead::Vec;

namespace {

Vec act(int a) {
  Vec v(1);
  v(0) = a;
  return v;
}

// Walks the agent from the start along `moves` and returns the last step.
Step walk(GridMazeEnv& env, const std::string& moves) {
  Step last;
  for (const char m : moves) {
    const int a = m == 'L'   ? lookahead::kMazeLeft
                  : m == 'D' ? lookahead::kMazeDown
                  : m == 'R' ? lookahead::kMazeRight
                             : lookahead::kMazeUp;
    last = env.step(act(a));
  }
  return last;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(maze)

BOOST_AUTO_TEST_CASE(dyna_maze_is_figure_8_2) {
  const GridMaze m = GridMaze::dyna_maze();
  BOOST_TEST(m.rows() == 6);
  BOOST_TEST(m.cols() == 9);
  BOOST_TEST(m.start_state() == 2 * 9 + 0);
  BOOST_TEST(m.is_goal(8));
  int walls = 0;
  for (int s = 0; s < m.num_states(); ++s) walls += m.is_wall(s) ? 1 : 0;
  BOOST_TEST(walls == 7);
  BOOST_TEST(m.shortest_path().value() == 14);
}

// Example 8.4's mazes: the path around both walls is 5k + 1 moves down and up
// (start row 2k down to row 4k, then up into the goal block's bottom row
// k - 1) plus 8k moves right, so 13k + 1; k = 1 is Figure 8.2's 14.
BOOST_AUTO_TEST_CASE(scaled_mazes_have_shortest_path_13k_plus_1) {
  for (int k = 1; k <= 5; ++k) {
    const GridMaze m = GridMaze::dyna_maze().scaled(k);
    BOOST_TEST(m.rows() == 6 * k);
    BOOST_TEST(m.cols() == 9 * k);
    int goals = 0;
    for (int s = 0; s < m.num_states(); ++s) goals += m.is_goal(s) ? 1 : 0;
    BOOST_TEST(goals == k * k);
    BOOST_TEST(m.shortest_path().value() == 13 * k + 1, "k = " << k);
  }
  BOOST_TEST(GridMaze::dyna_maze().scaled(1).text() == GridMaze::dyna_maze().text());
  BOOST_CHECK_THROW(GridMaze::dyna_maze().scaled(0), Error);
}

BOOST_AUTO_TEST_CASE(moves_stop_at_walls_and_borders_and_the_goal_terminates) {
  GridMazeEnv env = make_maze("dyna-maze");
  BOOST_TEST(env.reset(0)(0) == 18.0);
  BOOST_TEST(walk(env, "L").observation(0) == 18.0);   // border
  BOOST_TEST(walk(env, "RR").observation(0) == 19.0);  // (2, 2) is a wall
  // The 14-step path: down 2, right 3, up 1, right 5, up 3.
  env.reset(0);
  const Step before = walk(env, "DDRRRURRRR");
  BOOST_TEST(before.observation(0) == 3.0 * 9 + 7);
  BOOST_TEST(!before.terminated);
  BOOST_TEST(before.reward == 0.0);
  const Step last = walk(env, "RUUU");
  BOOST_TEST(last.observation(0) == 8.0);
  BOOST_TEST(last.terminated);
  BOOST_TEST(last.reward == 1.0);
  BOOST_TEST(env.elapsed_steps() == 14);
  const Step after = env.step(act(lookahead::kMazeDown));  // absorbing goal
  BOOST_TEST(after.observation(0) == 8.0);
  BOOST_TEST(after.terminated);
  BOOST_TEST(after.reward == 0.0);
}

BOOST_AUTO_TEST_CASE(blocking_maze_moves_its_gap_after_1000_steps) {
  GridMazeEnv env = make_maze("blocking-maze");
  BOOST_TEST(env.maze().shortest_path().value() == 10);
  BOOST_TEST(env.maze().is_wall(3 * 9 + 0));
  env.reset(0);
  for (int i = 0; i < 999; ++i) env.step(act(lookahead::kMazeLeft));
  BOOST_TEST(env.total_steps() == 999);
  BOOST_TEST(env.maze().is_wall(3 * 9 + 0));
  env.step(act(lookahead::kMazeLeft));
  // Step 1000 has been taken: step 1001 sees the new layout; resets keep the clock.
  env.reset(1);
  BOOST_TEST(env.total_steps() == 1000);
  BOOST_TEST(!env.maze().is_wall(3 * 9 + 0));
  BOOST_TEST(env.maze().is_wall(3 * 9 + 8));
  BOOST_TEST(env.maze().shortest_path().value() == 16);
  // The old path through the right end is now blocked.
  BOOST_TEST(walk(env, "RRRRRUU").observation(0) == 4.0 * 9 + 8);
  // Clones copy the clock.
  auto copy = env.clone();
  BOOST_TEST(static_cast<GridMazeEnv&>(*copy).total_steps() == env.total_steps());
}

BOOST_AUTO_TEST_CASE(shortcut_maze_opens_a_shortcut_after_3000_steps) {
  GridMazeEnv env = make_maze("shortcut-maze");
  BOOST_TEST(env.change()->at_step == 3000);
  BOOST_TEST(env.maze().shortest_path().value() == 16);
  env.reset(0);
  for (int i = 0; i < 3000; ++i) env.step(act(lookahead::kMazeDown));
  BOOST_TEST(env.maze().shortest_path().value() == 10);
  env.reset(0);
  const Step s = walk(env, "RRRRRUUUUU");
  BOOST_TEST(s.terminated);
  BOOST_TEST(s.reward == 1.0);
}

BOOST_AUTO_TEST_CASE(bad_mazes_and_states_are_errors) {
  BOOST_CHECK_THROW(GridMaze::from_text(""), Error);
  BOOST_CHECK_THROW(GridMaze::from_text("S.G\n.."), Error);   // not rectangular
  BOOST_CHECK_THROW(GridMaze::from_text("S.x\n..G"), Error);  // unknown cell
  BOOST_CHECK_THROW(GridMaze::from_text("S.S\n..G"), Error);  // two starts
  BOOST_CHECK_THROW(GridMaze::from_text("S..\n..."), Error);  // no goal
  BOOST_TEST(GridMaze::from_text("S#G\r\n...\r\n").shortest_path().value() == 4);
  BOOST_TEST(!GridMaze::from_text("S#G\n.#.\n").shortest_path().has_value());
  BOOST_CHECK_THROW(
      GridMazeEnv(GridMaze::from_text("S.G"), MazeWallChange{10, GridMaze::from_text("S..\n..G")}),
      Error);  // another size
  BOOST_CHECK_THROW(
      GridMazeEnv(GridMaze::from_text("S.G"), MazeWallChange{10, GridMaze::from_text(".SG")}),
      Error);  // another start
  BOOST_CHECK_THROW(make_maze("dyna-maze-k0"), Error);
  // Scaled mazes stay within a lake's 256 x 256: k up to kMaxMazeScale.
  BOOST_TEST(make_maze("dyna-maze-k28").num_states() == 168 * 252);
  BOOST_TEST(lookahead::test::contains(
      lookahead::test::error_of([] { make_maze("dyna-maze-k29"); }), "k = 29 is more than 28"));
  BOOST_CHECK_THROW(make_maze("maze"), Error);
  BOOST_TEST(make_maze("dyna-maze-k3").num_states() == 18 * 27);
  GridMazeEnv env = make_maze("dyna-maze");
  BOOST_CHECK_THROW(env.step(act(0)), Error);  // before reset
  env.reset(0);
  BOOST_CHECK_THROW(env.step(act(4)), Error);
  BOOST_CHECK_THROW(env.set_state(act(54)), Error);
  env.set_state(act(2 * 9 + 2));  // a wall cell is a valid state
  BOOST_TEST(env.step(act(lookahead::kMazeRight)).observation(0) == 2.0 * 9 + 3);
}

BOOST_AUTO_TEST_SUITE_END()
