#pragma once
/// \file
/// The seed's questions (the homework's, with the textbook's claims to
/// confirm or refute by measurement), by id. A finding names the claim it
/// tests by the claim's id; an experiment's spec names the questions it
/// answers by theirs; the report is organised by this list.

#include <string>
#include <vector>

namespace lookahead::lab {

/// One textbook claim, as the measurements test it.
struct Claim {
  std::string id;    ///< short and stable, e.g. "lqr-converges-5-10"
  std::string text;  ///< the claim in one line
};

struct Question {
  std::string id;      ///< "<task>.<number>", e.g. "3.1"; "<task>.x" beyond the questions
  int task = 0;        ///< 1 search/MuZero, 2 Dyna-Q, 3 MPC
  std::string number;  ///< "1", "2", ... or "extra"
  std::string text;
  /// Ids of the claims the question's answer makes (a claim may serve two
  /// questions; the first lists it in the report's claims table).
  std::vector<std::string> claims;
  /// The short conceptual answer, with the formula it rests on: written once
  /// per question, shown above the measurements that test it.
  std::string answer;
};

/// Titles of the three tasks, by task number 1..3.
std::string task_title(int task);
/// Every question, task by task, in the homework's order.
const std::vector<Question>& questions();
/// Every claim.
const std::vector<Claim>& claims();
/// The question / claim with this id; Error naming it when there is none.
const Question& find_question(const std::string& id);
const Claim& find_claim(const std::string& id);
/// The questions whose claims include `claim_id`, in order.
std::vector<const Question*> questions_of_claim(const std::string& claim_id);

}  // namespace lookahead::lab
