#include "report_document.hpp"

#include <algorithm>
#include <sstream>

#include <lookahead/dynamics/csv.hpp>

namespace lookahead::cli {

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

// Applies **bold** and `code` marks with the given escaper and tags.
template <class Escape>
std::string inline_marks(const std::string& s, Escape esc, const std::string& b_open,
                         const std::string& b_close, const std::string& c_open,
                         const std::string& c_close) {
  std::string out;
  bool bold = false, code = false;
  std::string run;
  auto flush = [&] {
    out += esc(run);
    run.clear();
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!code && s.compare(i, 2, "**") == 0) {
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
  return inline_marks(s, html_escape, "<strong>", "</strong>", "<code>", "</code>");
}

std::string latex_inline(const std::string& s) {
  return inline_marks(s, latex_escape, "\\textbf{", "}", "\\texttt{", "}");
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
        os << "|";
        for (const auto& h : b.header) os << " " << md_cell(h) << " |";
        os << "\n|";
        for (std::size_t i = 0; i < b.header.size(); ++i) os << " --- |";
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
    }
  }
  return os.str();
}

std::string render_html(const ReportDocument& doc, const std::string& report_dir) {
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
     << html_escape(doc.title) << "</title>\n<style>\n"
     << "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;"
        "line-height:1.45;color:#222}\n"
     << "table{border-collapse:collapse;margin:1em 0;font-size:90%}\n"
     << "td,th{border:1px solid #ccc;padding:.2em .5em;text-align:right}\n"
     << "th{background:#f3f3f3}\nimg{max-width:100%}\nfigure{margin:1em 0}\n"
     << "figcaption{font-style:italic;color:#555}\ncode,pre{background:#f6f6f6}\n"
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
      case ReportBlock::Kind::Table:
        os << "<table>\n<tr>";
        for (const auto& h : b.header) os << "<th>" << html_inline(h) << "</th>";
        os << "</tr>\n";
        for (const auto& r : b.rows) {
          os << "<tr>";
          for (const auto& c : r) os << "<td>" << html_inline(c) << "</td>";
          os << "</tr>\n";
        }
        os << "</table>\n";
        break;
      case ReportBlock::Kind::Code:
        os << "<pre>" << html_escape(b.text) << "</pre>\n";
        break;
    }
  }
  os << "</body>\n</html>\n";
  return os.str();
}

std::string render_latex(const ReportDocument& doc) {
  std::ostringstream os;
  os << "\\documentclass[10pt]{article}\n\\usepackage[margin=2cm]{geometry}\n"
     << "\\usepackage{graphicx}\n\\usepackage{longtable}\n\\usepackage[T1]{fontenc}\n"
     << "\\usepackage{textcomp}\n\\begin{document}\n";
  static const char* sections[] = {"\\section*{", "\\section{", "\\subsection{", "\\subsubsection{",
                                   "\\paragraph{"};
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
      case ReportBlock::Kind::Table:
        os << "{\\small\\begin{longtable}{" << std::string(b.header.size(), 'r') << "}\n";
        for (std::size_t i = 0; i < b.header.size(); ++i)
          os << (i ? " & " : "") << latex_inline(b.header[i]);
        os << " \\\\\\hline\n";
        for (const auto& r : b.rows) {
          for (std::size_t i = 0; i < r.size(); ++i) os << (i ? " & " : "") << latex_inline(r[i]);
          os << " \\\\\n";
        }
        os << "\\end{longtable}}\n";
        break;
      case ReportBlock::Kind::Code:
        os << "\\begin{verbatim}\n"
           << b.text << (b.text.ends_with('\n') ? "" : "\n") << "\\end{verbatim}\n";
        break;
    }
  }
  os << "\\end{document}\n";
  return os.str();
}

}  // namespace lookahead::cli
