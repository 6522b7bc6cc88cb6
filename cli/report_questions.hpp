#pragma once
// The seed's questions (the homework's, with the textbook claims to test)
// and which experiments answer each. The report is organised by this list.

#include <string>
#include <vector>

namespace lookahead::cli {

struct QuestionSource {
  std::string experiment;  ///< an experiment name, e.g. "dyna-planning"
  /// Findings of that experiment shown under this question: those whose
  /// claim contains one of these words (case-insensitive); empty = all.
  std::vector<std::string> claim_words;
};

struct ReportQuestion {
  int task = 0;        ///< 1 search/MuZero, 2 Dyna-Q, 3 MPC
  std::string number;  ///< "1", "2", ... or "extra"
  std::string text;
  std::vector<std::string> claims;  ///< the textbook's answer, as claims to test
  std::vector<QuestionSource> sources;
};

/// Titles of the three tasks, by task number 1..3.
std::string task_title(int task);
/// Every question, task by task, in the homework's order.
const std::vector<ReportQuestion>& report_questions();

}  // namespace lookahead::cli
