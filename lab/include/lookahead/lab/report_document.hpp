#pragma once
// The report as a small document model, rendered three ways: Markdown (reads
// on any forge), self-contained HTML (figures embedded as data URIs) and
// LaTeX. Text is plain except for three inline marks that every renderer
// understands: **bold**, `code` and [text](target) links (a file beside the
// report or an #anchor; LaTeX keeps the text only). A Contents block is the
// table of contents: each renderer lists there the document's level-2 and
// level-3 headings that carry an anchor (LaTeX lets \tableofcontents do it),
// so the list cannot disagree with the headings.

#include <string>
#include <vector>

namespace lookahead::lab {

struct ReportBlock {
  enum class Kind { Heading, Paragraph, Bullets, Figure, Table, Code, Contents };
  Kind kind = Kind::Paragraph;
  int level = 1;                    ///< Heading: 1 (title) to 4
  std::string text;                 ///< Heading/Paragraph/Code text; Figure caption;
                                    ///< Contents title
  std::string anchor;               ///< Heading: id for links ("" = none)
  std::vector<std::string> items;   ///< Bullets
  std::string path;                 ///< Figure: path relative to the report directory
  std::vector<std::string> header;  ///< Table
  std::vector<std::vector<std::string>> rows;
};

struct ReportDocument {
  std::string title;
  std::vector<ReportBlock> blocks;

  void heading(int level, std::string text, std::string anchor = "");
  void paragraph(std::string text);
  void bullets(std::vector<std::string> items);
  void figure(std::string path, std::string caption);
  void table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows);
  void code(std::string text);
  /// The table of contents, placed here: level-2 and level-3 headings with anchors.
  void contents(std::string title = "Contents");
};

std::string render_markdown(const ReportDocument& doc);
/// `report_dir` is where Figure paths are resolved; each PNG is embedded.
std::string render_html(const ReportDocument& doc, const std::string& report_dir);
std::string render_latex(const ReportDocument& doc);

/// Base64 (RFC 4648, with padding).
std::string base64(const std::string& bytes);

}  // namespace lookahead::lab
