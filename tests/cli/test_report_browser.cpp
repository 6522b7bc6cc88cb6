// The HTML report in a real browser: Debian's chromium, headless, opens
// index.html of the tiny report in a 1280 px wide frame and checks what a
// reader would see: every figure decoded, nothing wider than the viewport
// (wide tables scroll in their own box), the claims table under "Claims at a
// glance" with rows and left-aligned claim text, a table of contents whose
// links all land, and nothing loaded from outside the file. A screenshot at
// that width stays in the build tree (LOOKAHEAD_TMP/report_browser/index.png,
// printed at --log_level=message).
//
// chromium is a test dependency (scripts/setup installs it): without it the
// test fails and says so, rather than passing having checked nothing.
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>

#include <lookahead/dynamics/csv.hpp>

#include "cli_test_support.hpp"

using namespace lookahead;
using lookahead::test::cli_tmp_dir;
using lookahead::test::quote;
using lookahead::test::run_cli;
namespace fs = std::filesystem;

namespace {

constexpr int viewport_width = 1280;
constexpr int viewport_height = 800;

// LOOKAHEAD_CHROMIUM when set, else `chromium` (Debian's name) on PATH.
std::string find_chromium() {
  if (const char* env = std::getenv("LOOKAHEAD_CHROMIUM")) return env;
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, end - start)) / "chromium";
    std::error_code ec;
    if (!candidate.parent_path().empty() && fs::is_regular_file(candidate, ec)) {
      return candidate.string();
    }
    start = end + 1;
  }
  return "";
}

std::string file_url(const fs::path& p) {
  std::string out = "file://";
  for (char c : fs::absolute(p).string()) {
    if (c == ' ' || c == '%' || c == '#' || c == '?' || c == '"' || c == '\'') {
      static const char* hex = "0123456789ABCDEF";
      out += '%';
      out += hex[(static_cast<unsigned char>(c) >> 4) & 15];
      out += hex[static_cast<unsigned char>(c) & 15];
    } else {
      out += c;
    }
  }
  return out;
}

std::string percent_decode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

struct BrowserRun {
  int code = -1;
  std::string out, err;
  double seconds = 0;
};

// One headless chromium call. As root (CI containers) it needs --no-sandbox;
// its own profile directory keeps it off the user's ~/.config and lets runs
// side by side not collide; `timeout` bounds a browser that hangs.
BrowserRun run_chromium(const std::string& chromium, const std::string& flags, const fs::path& dir,
                        const std::string& tag) {
  const fs::path out = dir / (tag + ".stdout"), err = dir / (tag + ".stderr");
  const std::string cmd = "timeout 120 " + quote(chromium) +
                          " --headless=new --no-sandbox --disable-gpu --disable-dev-shm-usage"
                          " --no-first-run --no-default-browser-check --user-data-dir=" +
                          quote((dir / "profile").string()) + " " + flags + " >" +
                          quote(out.string()) + " 2>" + quote(err.string());
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  BrowserRun r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text_file(out.string());
  r.err = read_text_file(err.string());
  return r;
}

// The check page: it loads the report in a frame of the viewport's size and,
// once the report and its images have loaded, writes what it measured into
// its own DOM, which --dump-dom prints. (file: pages are cross-origin to
// each other unless chromium runs with --allow-file-access-from-files.)
// The verdict is JSON, percent-encoded so that the DOM dump leaves it alone.
std::string check_page(const std::string& report_url) {
  return R"(<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>report check</title></head>
<body style="margin:0">
<pre id="verdict">pending</pre>
<iframe id="report" src=")" +
         report_url + R"(" style="width:)" + std::to_string(viewport_width) +
         "px;height:" + std::to_string(viewport_height) + R"(px;border:0"></iframe>
<script>
function describe(e) {
  return e.tagName.toLowerCase() + (e.id ? '#' + e.id : '') +
         (typeof e.className === 'string' && e.className ? '.' + e.className.split(' ').join('.') : '');
}
// Inside a box that scrolls or clips sideways (a wide table's wrapper), an
// element may be wider than the page without the page scrolling.
function clipped(e, win) {
  const doc = e.ownerDocument;
  for (let p = e.parentElement; p && p !== doc.body && p !== doc.documentElement; p = p.parentElement)
    if (win.getComputedStyle(p).overflowX !== 'visible') return true;
  return false;
}
const frame = document.getElementById('report');
frame.addEventListener('load', () => {
  const v = {};
  try {
    const doc = frame.contentDocument, win = frame.contentWindow, root = doc.documentElement;
    v.inner_width = win.innerWidth;
    v.client_width = root.clientWidth;
    v.scroll_width = root.scrollWidth;
    v.scroll_height = root.scrollHeight;
    const images = Array.from(doc.images);
    v.images = images.length;
    v.broken_images = images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt);
    v.images_too_wide = images.filter(i => {
      const r = i.getBoundingClientRect();
      return r.right > root.clientWidth + 0.5 || r.width > i.parentElement.clientWidth + 0.5;
    }).map(i => i.alt);
    // The outermost elements that stick out (not each of their children).
    v.too_wide = [];
    const wide = new Set();
    for (const e of doc.body.querySelectorAll('*')) {
      const r = e.getBoundingClientRect();
      if (r.right <= root.clientWidth + 0.5 || clipped(e, win)) continue;
      wide.add(e);
      if (!wide.has(e.parentElement) && v.too_wide.length < 10)
        v.too_wide.push(describe(e) + ' right=' + Math.round(r.right));
    }
    const glance = doc.getElementById('glance');
    v.glance_heading = glance ? glance.tagName.toLowerCase() + ': ' + glance.textContent : '';
    let table = null;
    for (let e = glance && glance.nextElementSibling; e && !/^H[12]$/.test(e.tagName);
         e = e.nextElementSibling) {
      table = e.tagName === 'TABLE' ? e : e.querySelector('table');
      if (table) break;
    }
    v.glance_rows = table ? table.querySelectorAll('tbody tr').length : -1;
    v.glance_columns = table ? Array.from(table.querySelectorAll('thead th')).map(h => h.textContent) : [];
    const claim = v.glance_columns.indexOf('claim');
    const cell = table && claim >= 0 && table.querySelector('tbody tr')
                     ? table.querySelector('tbody tr').cells[claim] : null;
    v.claim_align = cell ? win.getComputedStyle(cell).textAlign : '';
    const toc = doc.querySelector('nav.toc');
    const links = toc ? Array.from(toc.querySelectorAll('a[href^="#"]')) : [];
    v.toc_links = links.length;
    v.toc_dangling = links.map(a => a.getAttribute('href'))
                         .filter(h => !doc.getElementById(decodeURIComponent(h.slice(1))));
    v.anchored_headings = doc.querySelectorAll('h2[id]:not(#contents), h3[id]').length;
    v.external = Array.from(doc.querySelectorAll('script, link, [src]'))
                     .filter(e => e.tagName === 'SCRIPT' || e.tagName === 'LINK' ||
                                  !e.getAttribute('src').startsWith('data:'))
                     .map(describe);
  } catch (e) {
    v.error = String(e);
  }
  document.getElementById('verdict').textContent = encodeURIComponent(JSON.stringify(v));
});
</script>
</body></html>
)";
}

std::string tail(const std::string& s, std::size_t n = 2000) {
  return s.size() <= n ? s : s.substr(s.size() - n);
}

std::string listed(const nlohmann::json& a) {
  std::string out;
  for (const auto& e : a) out += (out.empty() ? "" : ", ") + e.get<std::string>();
  return out;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(report_browser)

BOOST_AUTO_TEST_CASE(tiny_report_reads_in_chromium_at_1280_px) {
  const std::string chromium = find_chromium();
  BOOST_REQUIRE_MESSAGE(!chromium.empty(),
                        "chromium is not installed, and this test needs a real browser: run "
                        "scripts/setup (it installs Debian's chromium), or point "
                        "LOOKAHEAD_CHROMIUM at a chromium binary");

  const fs::path dir = cli_tmp_dir("report_browser");
  const fs::path report = dir / "report";
  fs::remove_all(report);
  fs::remove_all(dir / "profile");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_cli("report --profile tiny --jobs 2 --quiet --out " + quote(report.string()),
                         "report", "report_browser");
  BOOST_REQUIRE_MESSAGE(r.code == 0, r.err);
  const double report_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const fs::path index = report / "index.html";
  BOOST_REQUIRE(fs::exists(index));

  const fs::path check = dir / "check.html";
  {
    std::ofstream f(check);
    f << check_page(file_url(index));
  }
  // The virtual time budget lets the page finish loading (and the check
  // run) before the DOM is dumped, without sleeping in real time.
  const auto dom =
      run_chromium(chromium,
                   "--allow-file-access-from-files --virtual-time-budget=10000 --dump-dom " +
                       quote(file_url(check)),
                   dir, "check");
  BOOST_REQUIRE_MESSAGE(dom.code == 0,
                        "chromium failed (exit " << dom.code << "): " << tail(dom.err));
  const std::string open = "<pre id=\"verdict\">";
  const std::size_t at = dom.out.find(open);
  const std::size_t end = at == std::string::npos ? at : dom.out.find("</pre>", at);
  BOOST_REQUIRE_MESSAGE(end != std::string::npos,
                        "no verdict in chromium's DOM dump: " << tail(dom.out) << tail(dom.err));
  const std::string encoded = dom.out.substr(at + open.size(), end - at - open.size());
  BOOST_REQUIRE_MESSAGE(encoded != "pending",
                        "the check page never saw the report load: " << tail(dom.err));
  const auto v = nlohmann::json::parse(percent_decode(encoded));
  BOOST_TEST_MESSAGE("browser verdict: " << v.dump());
  BOOST_REQUIRE_MESSAGE(!v.contains("error"), v.value("error", std::string()));

  // The viewport is what the test says it is, and the page fits it.
  BOOST_TEST(v.at("inner_width").get<int>() == viewport_width);
  BOOST_TEST(v.at("scroll_width").get<int>() <= v.at("client_width").get<int>(),
             "the page scrolls sideways: scrollWidth "
                 << v.at("scroll_width") << " > " << v.at("client_width")
                 << "; too wide: " << listed(v.at("too_wide")));
  BOOST_TEST(v.at("too_wide").empty(), "wider than the viewport: " << listed(v.at("too_wide")));

  // Every figure of the report is in the page and decoded, and fits.
  const std::string md = read_text_file((report / "index.md").string());
  int figures = 0;
  for (std::size_t p = md.find("]("); p != std::string::npos; p = md.find("](", p + 1))
    figures += md.compare(p + 2, 8, "figures/") == 0;
  BOOST_TEST(figures > 0);
  BOOST_TEST(v.at("images").get<int>() == figures);
  BOOST_TEST(v.at("broken_images").empty(), "not decoded: " << listed(v.at("broken_images")));
  BOOST_TEST(v.at("images_too_wide").empty(), "too wide: " << listed(v.at("images_too_wide")));

  // The claims table: under its heading, with rows, the claim text left-aligned.
  BOOST_TEST(v.at("glance_heading").get<std::string>() == "h2: Claims at a glance");
  BOOST_TEST(v.at("glance_rows").get<int>() >= 1);
  BOOST_TEST(v.at("claim_align").get<std::string>() == "left");

  // The table of contents lists every anchored level-2 and level-3 heading,
  // and every link lands.
  BOOST_TEST(v.at("toc_links").get<int>() == v.at("anchored_headings").get<int>());
  BOOST_TEST(v.at("toc_links").get<int>() > 3);
  BOOST_TEST(v.at("toc_dangling").empty(), "dangling: " << listed(v.at("toc_dangling")));

  // Self-contained: no script, stylesheet link or image from outside the file.
  BOOST_TEST(v.at("external").empty(), "external: " << listed(v.at("external")));

  // The screenshot: the page at the viewport's width, as tall as the page
  // but at most 16000 px (the tiny report of every family is about 45000 px
  // tall; its top holds the contents and the claims table).
  const fs::path png = dir / "index.png";
  fs::remove(png);
  const int height = std::min(std::max(v.at("scroll_height").get<int>(), viewport_height), 16000);
  const auto shot = run_chromium(chromium,
                                 "--virtual-time-budget=10000 --screenshot=" + quote(png.string()) +
                                     " --window-size=" + std::to_string(viewport_width) + "," +
                                     std::to_string(height) + " " + quote(file_url(index)),
                                 dir, "screenshot");
  BOOST_REQUIRE_MESSAGE(
      shot.code == 0, "chromium screenshot failed (exit " << shot.code << "): " << tail(shot.err));
  BOOST_REQUIRE(fs::exists(png));
  BOOST_TEST(read_text_file(png.string()).starts_with("\x89PNG"));
  BOOST_TEST_MESSAGE("screenshot: " << png.string() << " (" << viewport_width << "x" << height
                                    << "); report " << report_seconds << " s, check " << dom.seconds
                                    << " s, screenshot " << shot.seconds << " s");
}

BOOST_AUTO_TEST_SUITE_END()
