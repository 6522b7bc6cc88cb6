#pragma once
/// \file
/// CvodeDynamics: a ContinuousDynamics integrated by SUNDIALS CVODES over one
/// control interval dt with zero-order-hold control, as a DiscreteDynamics.
/// Jacobians dx+/dx and dx+/du come from CVODES forward sensitivities.

#include <memory>
#include <string>

#include <lookahead/dynamics/continuous_dynamics.hpp>
#include <lookahead/dynamics/discrete_dynamics.hpp>
#include <lookahead/dynamics/error.hpp>

namespace lookahead {

struct CvodeOptions {
  enum class Method { Adams, Bdf };
  Method method = Method::Adams;  ///< non-stiff pendulums: Adams takes fewer steps
  double rtol = 1e-10;
  double atol = 1e-10;
  long max_steps = 100000;  ///< internal steps per interval (CVodeSetMaxNumSteps)
  /// Include the sensitivities in CVODE's error test (more accurate Jacobians).
  bool sensitivity_error_control = true;
  /// Throws Error naming the field: rtol/atol must be finite and >= 0, not both
  /// zero; max_steps > 0.
  void validate() const;
};

/// What one interval's integration did. Never throws for a CVODE failure:
/// `ok` is false, `flag` is CVODE's return flag and `flag_name` its name.
/// A right-hand side with a non-finite entry is a recoverable error for CVODE
/// (it retries with smaller steps, then fails with its own flag). Should the
/// final state or a sensitivity still come out non-finite, the result is
/// ok = false with CV_RHSFUNC_FAIL; should CVODE report success short of dt
/// (a finite but huge right-hand side underflows its step size to 0), ok =
/// false with CV_TOO_CLOSE.
struct IntegrationResult {
  bool ok = false;
  int flag = 0;           ///< on success CV_SUCCESS or CV_TSTOP_RETURN
  std::string flag_name;  ///< e.g. "CV_TOO_MUCH_WORK"
  /// CVODE's own message when it gave one (its last warning on success), plus
  /// the text of an exception thrown by the model's callbacks.
  std::string message;
  Vec x;               ///< state at t0 + dt (valid when ok)
  Mat Fx, Fu;          ///< sensitivities (when requested and ok)
  long steps = 0;      ///< internal CVODE steps
  long rhs_evals = 0;  ///< state right-hand side evaluations (CVodeGetNumRhsEvals)
};

/// Thrown by CvodeDynamics::step / jacobians (which have no status channel)
/// when CVODE fails; the message names the flag.
class IntegrationError : public Error {
 public:
  IntegrationError(const std::string& what, int flag, std::string flag_name)
      : Error(what), flag_(flag), flag_name_(std::move(flag_name)) {}
  int flag() const { return flag_; }
  const std::string& flag_name() const { return flag_name_; }

 private:
  int flag_;
  std::string flag_name_;
};

/// Immutable and thread-safe: each call borrows a CVODE workspace from an
/// internal pool (one is made by the constructor, more on demand, up to one per
/// concurrent caller). Each call restarts CVODE at t = 0, so a result depends
/// only on (x, u, dt, options), never on earlier calls.
class CvodeDynamics final : public DiscreteDynamics {
 public:
  CvodeDynamics(std::shared_ptr<const ContinuousDynamics> model, double dt,
                CvodeOptions options = {});
  ~CvodeDynamics() override;
  CvodeDynamics(const CvodeDynamics&) = delete;
  CvodeDynamics& operator=(const CvodeDynamics&) = delete;

  int nx() const override;
  int nu() const override;
  /// Integrates from x over [0, dt] with u held; with_sensitivities also fills Fx, Fu.
  IntegrationResult integrate(const Vec& x, const Vec& u, bool with_sensitivities) const;
  Vec step(const Vec& x, const Vec& u) const override;  ///< throws IntegrationError
  void jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const override;
  Vec step_with_jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const override;
  std::string name() const override;

  double dt() const { return dt_; }
  const ContinuousDynamics& model() const { return *model_; }
  const CvodeOptions& options() const { return options_; }

 private:
  struct Workspace;
  struct Pool;
  std::shared_ptr<const ContinuousDynamics> model_;
  double dt_;
  CvodeOptions options_;
  std::unique_ptr<Pool> pool_;
};

}  // namespace lookahead
