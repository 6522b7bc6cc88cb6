#pragma once
// The figure of each experiment table, by family. Each returns nullopt for a
// name that is not one of its family's experiments; `suffix` names the
// table ("" for the main one). Used by `lookahead experiment` and `lookahead
// report` alike, so a figure looks the same in both.

#include <optional>
#include <string>

#include "plot.hpp"

namespace lookahead::cli {

std::optional<Figure> mpc_figure(const std::string& name, const std::string& suffix);
std::optional<Figure> dyna_figure(const std::string& name, const std::string& suffix);
std::optional<Figure> search_figure(const std::string& name, const std::string& suffix);
std::optional<Figure> muzero_figure(const std::string& name, const std::string& suffix);

}  // namespace lookahead::cli
