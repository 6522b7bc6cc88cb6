#pragma once
/// \file
/// The random draws searches need, on lookahead::Rng (the std distributions
/// are implementation-defined; normal draws are Rng::normal): Gamma variates, Dirichlet noise
/// for the root prior, and moves drawn from visit counts with a temperature.

#include <span>
#include <vector>

#include <lookahead/dynamics/random.hpp>

namespace lookahead::search {

/// A Gamma(shape, 1) draw by Marsaglia & Tsang (2000); for shape < 1 the
/// boost Gamma(shape + 1)·U^(1/shape). Throws Error unless shape > 0 and finite.
double sample_gamma(double shape, Rng& rng);

/// Fills `out` with one draw of the symmetric Dirichlet(alpha, ..., alpha)
/// over out.size() components (entries >= 0, sum 1). Computed in log space
/// so that small alpha (many components near 0) never gives a 0/0. Throws
/// Error for alpha <= 0 or an empty `out`.
void sample_dirichlet(double alpha, std::span<double> out, Rng& rng);

/// prior <- (1 - fraction)·prior + fraction·Dirichlet(alpha). With fraction 0
/// the prior is left bit-for-bit unchanged and no random number is drawn.
/// Throws Error for fraction outside [0, 1] or alpha <= 0.
void add_dirichlet_noise(std::span<double> prior, double alpha, double fraction, Rng& rng);

/// π(a) ∝ N(a)^(1/τ). τ = 0 puts all mass on the most visited actions (split
/// evenly between ties); small τ > 0 is computed as (N/N_max)^(1/τ), so it
/// tends to the same limit without overflow. Throws Error for τ < 0 or not
/// finite, empty visits, negative counts, or all counts 0.
std::vector<double> visit_distribution(std::span<const int> visits, double temperature);

/// A standard Gumbel draw -log(-log(U)), U uniform on the open interval
/// (0, 1) so that the result is always finite.
double sample_gumbel(Rng& rng);

/// π(a) ∝ p(a)^(1/τ) over non-negative `probabilities` (e.g. a policy prior):
/// τ = 1 is p renormalised, τ = 0 puts all mass on the largest entries (split
/// evenly between ties). Throws Error for τ < 0 or not finite, no entries, a
/// negative or non-finite entry, or all entries 0.
std::vector<double> tempered_distribution(std::span<const double> probabilities,
                                          double temperature);

/// Index i drawn with probability p[i] / sum p (p non-negative, sum > 0).
int sample_index(std::span<const double> probabilities, Rng& rng);

/// A move from visit counts: τ = 0 the most visited (ties drawn uniformly),
/// otherwise drawn from visit_distribution(visits, τ).
int select_action(std::span<const int> visits, double temperature, Rng& rng);

}  // namespace lookahead::search
