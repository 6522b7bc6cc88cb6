// The TOML config reader and the report's document renderers.
#include <boost/test/unit_test.hpp>

#include <lookahead/lab/report_document.hpp>
#include "../test_support.hpp"
#include "config.hpp"

using lookahead::test::contains;
using lookahead::test::error_of;
using namespace lookahead::cli;
using namespace lookahead::lab;

BOOST_AUTO_TEST_SUITE(config)

BOOST_AUTO_TEST_CASE(reads_typed_values_and_keeps_defaults) {
  ConfigFile f = ConfigFile::parse(
      "jobs = 3\nname = \"quick\"\n[train]\nlr = 0.5\nsteps = [1, 2, 3]\nscale = 2\n", "t.toml");
  ConfigSection root = f.root();
  int jobs = 1, absent = 7;
  std::string name;
  root.read("jobs", jobs, 1, 8);
  root.read("absent", absent, 0, 10);
  root.read("name", name, {"quick", "full"});
  ConfigSection train = root.section("train");
  double lr = 0, scale = 0;
  std::vector<int> steps;
  std::vector<double> one;
  train.read("lr", lr, 0, 1);
  train.read("steps", steps, 0, 10);
  train.read("scale", scale, 0, 10);  // an integer is a number too
  train.read_numbers("lr", one);
  f.finish();
  BOOST_TEST(jobs == 3);
  BOOST_TEST(absent == 7);
  BOOST_TEST(name == "quick");
  BOOST_TEST(lr == 0.5);
  BOOST_TEST(scale == 2.0);
  BOOST_TEST((steps == std::vector<int>{1, 2, 3}));
  BOOST_TEST((one == std::vector<double>{0.5}));
  BOOST_TEST((train.keys() == std::vector<std::string>{"lr", "scale", "steps"}));
}

BOOST_AUTO_TEST_CASE(errors_name_the_file_and_the_key) {
  auto read_int = [](const std::string& text) {
    ConfigFile f = ConfigFile::parse(text, "bad.toml");
    int v = 0;
    f.root().section("train").read("steps", v, 1, 100);
    f.finish();
  };
  BOOST_TEST(contains(error_of([&] { read_int("[train]\nsteps = 0\n"); }),
                      "bad.toml: train.steps (line 2) = 0 is out of range [1, 100]"));
  BOOST_TEST(contains(error_of([&] { read_int("[train]\nsteps = 1.5\n"); }),
                      "train.steps (line 2) must be an integer, not a number"));
  BOOST_TEST(contains(error_of([&] { read_int("[train]\nsteps = 5\nstesp = 4\n"); }),
                      "unknown key 'train.stesp' (line 3) (valid in [train]: steps)"));
  BOOST_TEST(contains(error_of([&] { read_int("[trian]\nsteps = 5\n"); }), "unknown key 'trian'"));
  BOOST_TEST(
      contains(error_of([&] { read_int("train = 3\n"); }), "train (line 1) must be a table"));
  BOOST_TEST(contains(error_of([&] { read_int("[train\nsteps = 5\n"); }), "bad.toml line 1"));
  BOOST_TEST(contains(error_of([] {
                        ConfigFile f = ConfigFile::parse("mode = \"fast\"\n", "m.toml");
                        std::string m;
                        f.root().read("mode", m, {"quick", "full"});
                      }),
                      "m.toml: mode (line 1) = 'fast' is not valid (valid: quick, full)"));
  BOOST_TEST(
      contains(error_of([] { ConfigFile::load("/nonexistent/x.toml"); }), "/nonexistent/x.toml"));
  // Only a regular file is a configuration: a directory read as empty text
  // and a device never ends.
  BOOST_TEST(contains(error_of([] { ConfigFile::load("/tmp", "--config"); }),
                      "--config: '/tmp' is a directory, not a configuration file"));
  BOOST_TEST(contains(error_of([] { ConfigFile::load("/dev/zero", "--config"); }),
                      "--config: '/dev/zero' is not a regular file"));
  BOOST_TEST(contains(error_of([] { ConfigFile::load("", "--config"); }), "--config: the path"));
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(report_document)

BOOST_AUTO_TEST_CASE(base64_matches_rfc4648_vectors) {
  BOOST_TEST(base64("") == "");
  BOOST_TEST(base64("f") == "Zg==");
  BOOST_TEST(base64("fo") == "Zm8=");
  BOOST_TEST(base64("foo") == "Zm9v");
  BOOST_TEST(base64("foobar") == "Zm9vYmFy");
}

BOOST_AUTO_TEST_CASE(renderers_escape_and_keep_the_marks) {
  ReportDocument d;
  d.title = "t";
  d.heading(1, "Title");
  d.paragraph("a **bold** and `x<y` & 50%");
  d.table({"a|b", "c"}, {{"1", "2"}});
  const std::string md = render_markdown(d);
  BOOST_TEST(contains(md, "# Title"));
  BOOST_TEST(contains(md, "| a\\|b | c |"));
  const std::string html = render_html(d, ".");
  BOOST_TEST(contains(html, "a <strong>bold</strong> and <code>x&lt;y</code> &amp; 50%"));
  const std::string tex = render_latex(d);
  BOOST_TEST(contains(tex, "\\textbf{bold}"));
  BOOST_TEST(contains(tex, "\\& 50\\%"));
}

BOOST_AUTO_TEST_CASE(contents_lists_anchored_level_2_and_3_headings) {
  ReportDocument d;
  d.heading(1, "Title");
  d.contents();
  d.heading(2, "Claims", "glance");
  d.heading(2, "Task 1", "task1");
  d.heading(3, "Q1. Why `x`?", "q1-1");
  d.heading(4, "an experiment", "exp-a");  // too deep for the contents
  d.heading(3, "no anchor");               // nothing to link to
  d.heading(2, "Details", "details");
  const std::string md = render_markdown(d);
  BOOST_TEST(contains(md,
                      "## Contents\n\n- [Claims](#glance)\n- [Task 1](#task1)\n"
                      "  - [Q1. Why `x`?](#q1-1)\n- [Details](#details)\n\n"));
  const std::string html = render_html(d, ".");
  BOOST_TEST(contains(html,
                      "<ul>\n<li><a href=\"#glance\">Claims</a></li>\n"
                      "<li><a href=\"#task1\">Task 1</a><ul>\n"
                      "<li><a href=\"#q1-1\">Q1. Why <code>x</code>?</a></li>\n"
                      "</ul></li>\n<li><a href=\"#details\">Details</a></li>\n</ul>\n"));
  BOOST_TEST(!contains(html, "#exp-a\">"));
  BOOST_TEST(contains(render_latex(d), "\\tableofcontents"));
}

BOOST_AUTO_TEST_CASE(text_columns_align_left_numbers_right_and_links_render) {
  ReportDocument d;
  const std::string claim = "longer horizons plan better, at a cost";
  d.table({"claim", "verdict", "value", "beside"},
          {{claim, "**partly confirmed**", "-1.5e-05", "0 / 1"}, {"it fails", "—", "—", "2 / 0"}});
  d.paragraph("Data: [data/a.csv](data/a.csv), in [`a`](#exp-a).");
  const std::string md = render_markdown(d);
  BOOST_TEST(contains(md, "| --- | --- | ---: | ---: |"));
  const std::string html = render_html(d, ".");
  BOOST_TEST(contains(html, "<div class=\"table-wrap\"><table>"));
  // Prose wraps; short text stays on one line; numbers (and "—") align right.
  BOOST_TEST(
      contains(html, "<tr><td>" + claim +
                         "</td><td class=\"short\"><strong>partly confirmed</strong></td>"
                         "<td class=\"num\">-1.5e-05</td><td class=\"num\">0 / 1</td></tr>"));
  BOOST_TEST(contains(html,
                      "Data: <a href=\"data/a.csv\">data/a.csv</a>, in "
                      "<a href=\"#exp-a\"><code>a</code></a>."));
  const std::string tex = render_latex(d);
  BOOST_TEST(contains(tex, "\\begin{longtable}{llrr}"));
  BOOST_TEST(contains(tex, "Data: data/a.csv, in \\texttt{a}."));
}

BOOST_AUTO_TEST_SUITE_END()
