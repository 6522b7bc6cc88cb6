#include <lookahead/lab/report_document.hpp>

#include <algorithm>
#include <cctype>
#include <sstream>

#include <lookahead/dynamics/csv.hpp>

namespace lookahead::lab {

void ReportDocument::heading(int level, std::string text, std::string anchor) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Heading;
  b.level = level;
  b.text = std::move(text);
  b.anchor = std::move(anchor);
  blocks.push_back(std::move(b));
}

void ReportDocument::paragraph(std::string text) {
  ReportBlock b;
  b.text = std::move(text);
  blocks.push_back(std::move(b));
}

void ReportDocument::bullets(std::vector<std::string> items) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Bullets;
  b.items = std::move(items);
  blocks.push_back(std::move(b));
}

void ReportDocument::figure(std::string path, std::string caption) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Figure;
  b.path = std::move(path);
  b.text = std::move(caption);
  blocks.push_back(std::move(b));
}

void ReportDocument::table(std::vector<std::string> header,
                           std::vector<std::vector<std::string>> rows) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Table;
  b.header = std::move(header);
  b.rows = std::move(rows);
  blocks.push_back(std::move(b));
}

void ReportDocument::code(std::string text) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Code;
  b.text = std::move(text);
  blocks.push_back(std::move(b));
}

void ReportDocument::contents(std::string title) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Contents;
  b.text = std::move(title);
  blocks.push_back(std::move(b));
}

std::string base64(const std::string& bytes) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += abc[(v >> 6) & 63];
    out += abc[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? abc[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

// Markdown: the marks are Markdown already; only table cells need '|' escaped.
std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string latex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Applies **bold**, `code` and [text](target) marks with the given escaper,
// tags and link writer (which gets the rendered text and the raw target).
template <class Escape, class Link>
std::string inline_marks(const std::string& s, Escape esc, const std::string& b_open,
                         const std::string& b_close, const std::string& c_open,
                         const std::string& c_close, Link link) {
  std::string out;
  bool bold = false, code = false;
  std::string run;
  auto flush = [&] {
    out += esc(run);
    run.clear();
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t close = s[i] == '[' && !code ? s.find(']', i) : std::string::npos;
    const std::size_t end = close != std::string::npos && s.compare(close, 2, "](") == 0
                                ? s.find(')', close + 2)
                                : std::string::npos;
    if (end != std::string::npos) {
      flush();
      out += link(
          inline_marks(s.substr(i + 1, close - i - 1), esc, b_open, b_close, c_open, c_close, link),
          s.substr(close + 2, end - close - 2));
      i = end;
    } else if (!code && s.compare(i, 2, "**") == 0) {
      flush();
      out += bold ? b_close : b_open;
      bold = !bold;
      ++i;
    } else if (s[i] == '`') {
      flush();
      out += code ? c_close : c_open;
      code = !code;
    } else {
      run += s[i];
    }
  }
  flush();
  if (code) out += c_close;
  if (bold) out += b_close;
  return out;
}

std::string html_inline(const std::string& s) {
  return inline_marks(s, html_escape, "<strong>", "</strong>", "<code>", "</code>",
                      [](const std::string& text, const std::string& target) {
                        return "<a href=\"" + html_escape(target) + "\">" + text + "</a>";
                      });
}

// LaTeX keeps a link's text only: the targets are files beside the report
// or anchors of the HTML page.
std::string latex_inline(const std::string& s) {
  return inline_marks(s, latex_escape, "\\textbf{", "}", "\\texttt{", "}",
                      [](const std::string& text, const std::string&) { return text; });
}

// One line of the table of contents: depth 0 for a level-2 heading, 1 for a
// level-3 one under it (a level-3 heading before any level-2 one is depth 0).
struct TocEntry {
  int depth = 0;
  std::string text, anchor;
};

std::vector<TocEntry> toc_entries(const ReportDocument& doc) {
  std::vector<TocEntry> out;
  bool under_level2 = false;
  for (const auto& b : doc.blocks) {
    if (b.kind != ReportBlock::Kind::Heading || b.anchor.empty()) continue;
    if (b.level == 2) {
      out.push_back({0, b.text, b.anchor});
      under_level2 = true;
    } else if (b.level == 3) {
      out.push_back({under_level2 ? 1 : 0, b.text, b.anchor});
    }
  }
  return out;
}

// A number as format_quoted writes it ("-12.5", "1e-05", "nan"), or several
// joined by " / " ("0 / 1"). The em dash (no value) is neither number nor text.
bool is_number(const std::string& s) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
  if (s.compare(i, std::string::npos, "nan") == 0 || s.compare(i, std::string::npos, "inf") == 0)
    return true;
  bool digits = false;
  auto digit_run = [&] {
    const std::size_t start = i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
    digits = digits || i > start;
  };
  digit_run();
  if (i < s.size() && s[i] == '.') {
    ++i;
    digit_run();
  }
  if (!digits) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    const std::size_t start = i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
    if (i == start) return false;
  }
  return i == s.size();
}

bool is_numbers(const std::string& s) {
  for (std::size_t start = 0;;) {
    const std::size_t at = s.find(" / ", start);
    if (!is_number(s.substr(start, at == std::string::npos ? std::string::npos : at - start)))
      return false;
    if (at == std::string::npos) return true;
    start = at + 3;
  }
}

// Which columns hold numbers: at least one number and no text. Those are
// right-aligned so digits line up; text columns read left-aligned.
std::vector<bool> numeric_columns(const ReportBlock& b) {
  std::vector<bool> numeric(b.header.size(), false);
  for (std::size_t c = 0; c < b.header.size(); ++c) {
    bool any = false, text = false;
    for (const auto& r : b.rows) {
      if (c >= r.size() || r[c] == "—" || r[c].empty()) continue;
      (is_numbers(r[c]) ? any : text) = true;
    }
    numeric[c] = any && !text;
  }
  return numeric;
}

bool column_flag(const std::vector<bool>& flags, std::size_t c) {
  return c < flags.size() && flags[c];
}

// Columns of short cells (names, verdicts, ids; at most 24 characters
// shown): kept on one line, so that "mpc-no-model" or "partly confirmed"
// does not break while the prose column beside it has room to wrap.
std::vector<bool> short_columns(const ReportBlock& b) {
  auto shown_length = [](const std::string& cell) {
    std::size_t n = 0;
    for (char c : cell)  // UTF-8 lead bytes only, and no marks
      n += (static_cast<unsigned char>(c) & 0xC0) != 0x80 && c != '*' && c != '`';
    return n;
  };
  std::vector<bool> short_cells(b.header.size(), false);
  for (std::size_t c = 0; c < b.header.size(); ++c) {
    short_cells[c] = std::all_of(b.rows.begin(), b.rows.end(), [&](const auto& r) {
      return c >= r.size() || shown_length(r[c]) <= 24;
    });
  }
  return short_cells;
}

// Markdown link text: brackets would end the link early.
std::string md_link_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '[' || c == ']') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string render_markdown(const ReportDocument& doc) {
  std::ostringstream os;
  for (const auto& b : doc.blocks) {
    switch (b.kind) {
      case ReportBlock::Kind::Heading:
        if (!b.anchor.empty()) os << "<a id=\"" << b.anchor << "\"></a>\n\n";
        os << std::string(b.level, '#') << " " << b.text << "\n\n";
        break;
      case ReportBlock::Kind::Paragraph:
        os << b.text << "\n\n";
        break;
      case ReportBlock::Kind::Bullets:
        for (const auto& i : b.items) os << "- " << i << "\n";
        os << "\n";
        break;
      case ReportBlock::Kind::Figure:
        os << "![" << b.text << "](" << b.path << ")\n\n*" << b.text << "*\n\n";
        break;
      case ReportBlock::Kind::Table: {
        const auto numeric = numeric_columns(b);
        os << "|";
        for (const auto& h : b.header) os << " " << md_cell(h) << " |";
        os << "\n|";
        for (std::size_t i = 0; i < b.header.size(); ++i)
          os << (column_flag(numeric, i) ? " ---: |" : " --- |");
        os << "\n";
        for (const auto& r : b.rows) {
          os << "|";
          for (const auto& c : r) os << " " << md_cell(c) << " |";
          os << "\n";
        }
        os << "\n";
        break;
      }
      case ReportBlock::Kind::Code:
        os << "```\n" << b.text << (b.text.ends_with('\n') ? "" : "\n") << "```\n\n";
        break;
      case ReportBlock::Kind::Contents:
        os << "## " << b.text << "\n\n";
        for (const auto& e : toc_entries(doc))
          os << std::string(2 * e.depth, ' ') << "- [" << md_link_text(e.text) << "](#" << e.anchor
             << ")\n";
        os << "\n";
        break;
    }
  }
  return os.str();
}

std::string render_html(const ReportDocument& doc, const std::string& report_dir) {
  std::ostringstream os;
  // Self-contained on purpose: no external CSS, script or font, so the file
  // reads the same opened from disk, mailed or archived. Text wraps inside
  // the column; a table too wide for it scrolls in its own box, so the page
  // never scrolls sideways.
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
     << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
     << html_escape(doc.title) << "</title>\n<style>\n"
     << "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;"
        "line-height:1.45;color:#222;background:#fff}\n"
     << "h1,h2,h3,h4{line-height:1.25}\n"
     << "h2{margin-top:2em;padding-bottom:.2em;border-bottom:1px solid #ddd}\n"
     << "p,li,figcaption,td,th{overflow-wrap:break-word}\n"
     << "nav.toc{margin:1.5em 0;padding:.5em 1.2em;background:#f8f8f8;border:1px solid #e3e3e3}\n"
     << "nav.toc h2{margin:.4em 0;border:0;font-size:1.15em}\n"
     << "nav.toc ul{margin:0;padding-left:1.3em;list-style:none}\n"
     << "nav.toc>ul{padding-left:0}\nnav.toc li{margin:.15em 0}\n"
     << "nav.toc>ul>li{margin-top:.4em}\nnav.toc>ul>li>a{font-weight:bold}\n"
     << "nav.toc ul ul{font-size:95%}\nnav.toc a{text-decoration:none}\n"
     << "nav.toc a:hover{text-decoration:underline}\n"
     << "a{color:#1a55a0}\n"
     << ".table-wrap{max-width:100%;overflow-x:auto;margin:1em 0}\n"
     << "table{border-collapse:collapse;font-size:90%}\n"
     << "td,th{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}\n"
     << "th{background:#f0f0f0}\ntbody tr:nth-child(even){background:#fafafa}\n"
     << "td.num,th.num{text-align:right;white-space:nowrap;font-variant-numeric:tabular-nums}\n"
     << "td.short{white-space:nowrap}\n"
     << "img{max-width:100%;height:auto}\nfigure{margin:1em 0}\n"
     << "figcaption{font-style:italic;color:#555}\ncode,pre{background:#f3f3f3}\n"
     << "pre{padding:.5em;overflow-x:auto}\n</style>\n</head>\n<body>\n";
  for (const auto& b : doc.blocks) {
    switch (b.kind) {
      case ReportBlock::Kind::Heading: {
        const int level = std::min(b.level, 6);
        os << "<h" << level;
        if (!b.anchor.empty()) os << " id=\"" << b.anchor << "\"";
        os << ">" << html_inline(b.text) << "</h" << level << ">\n";
        break;
      }
      case ReportBlock::Kind::Paragraph:
        os << "<p>" << html_inline(b.text) << "</p>\n";
        break;
      case ReportBlock::Kind::Bullets:
        os << "<ul>\n";
        for (const auto& i : b.items) os << "<li>" << html_inline(i) << "</li>\n";
        os << "</ul>\n";
        break;
      case ReportBlock::Kind::Figure:
        os << "<figure><img alt=\"" << html_escape(b.text) << "\" src=\"data:image/png;base64,"
           << base64(read_text_file(report_dir + "/" + b.path)) << "\"><figcaption>"
           << html_inline(b.text) << "</figcaption></figure>\n";
        break;
      case ReportBlock::Kind::Table: {
        const auto numeric = numeric_columns(b);
        const auto short_cells = short_columns(b);
        auto cell = [&](const char* tag, std::size_t c, const std::string& text) {
          os << "<" << tag
             << (column_flag(numeric, c)       ? " class=\"num\">"
                 : column_flag(short_cells, c) ? " class=\"short\">"
                                               : ">")
             << html_inline(text) << "</" << tag << ">";
        };
        os << "<div class=\"table-wrap\"><table>\n<thead><tr>";
        for (std::size_t c = 0; c < b.header.size(); ++c) cell("th", c, b.header[c]);
        os << "</tr></thead>\n<tbody>\n";
        for (const auto& r : b.rows) {
          os << "<tr>";
          for (std::size_t c = 0; c < r.size(); ++c) cell("td", c, r[c]);
          os << "</tr>\n";
        }
        os << "</tbody>\n</table></div>\n";
        break;
      }
      case ReportBlock::Kind::Code:
        os << "<pre>" << html_escape(b.text) << "</pre>\n";
        break;
      case ReportBlock::Kind::Contents: {
        os << "<nav class=\"toc\" aria-labelledby=\"contents\">\n<h2 id=\"contents\">"
           << html_inline(b.text) << "</h2>\n";
        int depth = -1;  // of the open <li>; -1 before the first
        for (const auto& e : toc_entries(doc)) {
          if (e.depth > depth) {
            for (; depth < e.depth; ++depth) os << "<ul>\n";
          } else {
            os << "</li>\n";
            for (; depth > e.depth; --depth) os << "</ul></li>\n";
          }
          os << "<li><a href=\"#" << html_escape(e.anchor) << "\">" << html_inline(e.text)
             << "</a>";
        }
        if (depth >= 0) os << "</li>\n";
        for (; depth > 0; --depth) os << "</ul></li>\n";
        if (depth == 0) os << "</ul>\n";
        os << "</nav>\n";
        break;
      }
    }
  }
  os << "</body>\n</html>\n";
  return os.str();
}

std::string render_latex(const ReportDocument& doc) {
  std::ostringstream os;
  os << "\\documentclass[10pt]{article}\n\\usepackage[margin=2cm]{geometry}\n"
     << "\\usepackage{graphicx}\n\\usepackage{longtable}\n\\usepackage[T1]{fontenc}\n"
     << "\\usepackage{textcomp}\n\\setcounter{tocdepth}{2}\n\\begin{document}\n";
  // Level 2 is a section so that \\tableofcontents (depth 2) lists levels 2
  // and 3, as the other renderers do; a level-1 heading after the title is
  // an unnumbered section.
  static const char* sections[] = {"\\section*{", "\\section*{", "\\section{", "\\subsection{",
                                   "\\subsubsection{"};
  bool first = true;
  for (const auto& b : doc.blocks) {
    switch (b.kind) {
      case ReportBlock::Kind::Heading:
        if (first && b.level == 1) {
          os << "\\title{" << latex_inline(b.text) << "}\n\\date{}\n\\maketitle\n";
        } else {
          os << sections[std::min(b.level, 4)] << latex_inline(b.text) << "}\n";
        }
        first = false;
        break;
      case ReportBlock::Kind::Paragraph:
        os << latex_inline(b.text) << "\n\n";
        break;
      case ReportBlock::Kind::Bullets:
        os << "\\begin{itemize}\n";
        for (const auto& i : b.items) os << "\\item " << latex_inline(i) << "\n";
        os << "\\end{itemize}\n";
        break;
      case ReportBlock::Kind::Figure:
        os << "\\begin{figure}[h]\\centering\\includegraphics[width=\\textwidth]{" << b.path
           << "}\\caption*{" << latex_inline(b.text) << "}\\end{figure}\n";
        break;
      case ReportBlock::Kind::Table: {
        const auto numeric = numeric_columns(b);
        std::string columns;
        for (std::size_t i = 0; i < b.header.size(); ++i)
          columns += column_flag(numeric, i) ? 'r' : 'l';
        os << "{\\small\\begin{longtable}{" << columns << "}\n";
        for (std::size_t i = 0; i < b.header.size(); ++i)
          os << (i ? " & " : "") << latex_inline(b.header[i]);
        os << " \\\\\\hline\n";
        for (const auto& r : b.rows) {
          for (std::size_t i = 0; i < r.size(); ++i) os << (i ? " & " : "") << latex_inline(r[i]);
          os << " \\\\\n";
        }
        os << "\\end{longtable}}\n";
        break;
      }
      case ReportBlock::Kind::Code:
        os << "\\begin{verbatim}\n"
           << b.text << (b.text.ends_with('\n') ? "" : "\n") << "\\end{verbatim}\n";
        break;
      case ReportBlock::Kind::Contents:
        os << "\\renewcommand{\\contentsname}{" << latex_inline(b.text) << "}\n\\tableofcontents\n";
        break;
    }
  }
  os << "\\end{document}\n";
  return os.str();
}

}  // namespace lookahead::lab
