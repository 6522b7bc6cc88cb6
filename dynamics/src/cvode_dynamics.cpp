#include <lookahead/dynamics/cvode_dynamics.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace lookahead {

namespace {

// Staggered corrector: CVODES first converges the state's Newton iteration and passes its
// error test, and only then solves the (linear) sensitivity systems with the same Newton
// matrix. A rejected step therefore wastes no sensitivity work, and the sensitivity solve
// needs a single linear solve per iteration.
constexpr int kSensMethod = CV_STAGGERED;

std::string flag_name_of(int flag) {
  // CVodeGetReturnFlagName returns a malloc'd buffer that the caller frees.
  char* raw = CVodeGetReturnFlagName(flag);
  if (raw == nullptr) return "CV_UNKNOWN(" + std::to_string(flag) + ")";
  std::string name(raw);
  std::free(raw);
  return name;
}

std::string shortest(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string format_vec(const Vec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) s += ", ";
    s += shortest(v(i));
  }
  return s + "]";
}

bool all_finite(const double* p, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver ls) const { SUNLinSolFree(ls); }
};
struct CvodeMemDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

/// An owned array of N_Vectors made by N_VCloneVectorArray.
class VectorArray {
 public:
  VectorArray() = default;
  ~VectorArray() { release(); }
  VectorArray(const VectorArray&) = delete;
  VectorArray& operator=(const VectorArray&) = delete;
  void reset(int count, N_Vector like) {
    release();
    v_ = N_VCloneVectorArray(count, like);
    count_ = v_ != nullptr ? count : 0;
  }
  N_Vector* get() const { return v_; }
  N_Vector operator[](int i) const { return v_[i]; }

 private:
  void release() {
    if (v_ != nullptr) N_VDestroyVectorArray(v_, count_);
    v_ = nullptr;
    count_ = 0;
  }

  N_Vector* v_ = nullptr;
  int count_ = 0;
};

}  // namespace

// --- options -------------------------------------------------------------------------------

void CvodeOptions::validate() const {
  if (method != Method::Adams && method != Method::Bdf)
    throw make_error("CvodeOptions: method = ", static_cast<int>(method),
                     " is neither Adams nor Bdf");
  if (!std::isfinite(rtol) || rtol < 0.0)
    throw make_error("CvodeOptions: rtol = ", rtol, " must be finite and >= 0");
  if (!std::isfinite(atol) || atol < 0.0)
    throw make_error("CvodeOptions: atol = ", atol, " must be finite and >= 0");
  if (rtol == 0.0 && atol == 0.0)
    throw make_error("CvodeOptions: rtol and atol are both 0; at least one must be > 0");
  if (max_steps <= 0) throw make_error("CvodeOptions: max_steps = ", max_steps, " must be > 0");
}

// --- workspace -----------------------------------------------------------------------------

/// Everything one integration mutates: the CVODES memory and its vectors, plus the scratch the
/// callbacks use (so they never allocate). Lives behind a unique_ptr, so `this` is stable for
/// CVODE's user-data pointers.
struct CvodeDynamics::Workspace {
  Workspace(const ContinuousDynamics& model, const CvodeOptions& options);
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  void run(const Vec& x, const Vec& u_in, double dt, bool with_sens, IntegrationResult& r);

  static int rhs_cb(sunrealtype t, N_Vector y, N_Vector ydot, void* data);
  static int jac_cb(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* data, N_Vector,
                    N_Vector, N_Vector);
  static int sens_cb(int ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector* yS,
                     N_Vector* ySdot, void* data, N_Vector, N_Vector);
  static void err_cb(int code, const char* module, const char* function, char* msg, void* data);

  void check(int flag, const char* call) const;
  void record_exception(const char* where) noexcept;

  const ContinuousDynamics& model;
  const int nx;
  const int nu;
  const int ns;
  Vec u;                        // zero-order-hold control for the current interval
  Mat A;                        // df/dx scratch for the sensitivity RHS
  Mat B;                        // df/du scratch
  std::string error_message;    // CVODE's last error
  std::string warning_message;  // CVODE's last warning
  std::string model_message;    // what a model callback threw

  // Declaration order is destruction order reversed: CVODE memory goes first, the context last.
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> ctx;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter> y;
  VectorArray yS;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter> J;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter> ls;
  std::unique_ptr<void, CvodeMemDeleter> mem;
};

CvodeDynamics::Workspace::Workspace(const ContinuousDynamics& m, const CvodeOptions& options)
    : model(m),
      nx(m.nx()),
      nu(m.nu()),
      ns(m.nx() + m.nu()),
      u(Vec::Zero(m.nu())),
      A(Mat::Zero(m.nx(), m.nx())),
      B(Mat::Zero(m.nx(), m.nu())) {
  SUNContext raw_ctx = nullptr;
  if (SUNContext_Create(nullptr, &raw_ctx) != 0 || raw_ctx == nullptr)
    throw make_error("CvodeDynamics(", model.name(), "): SUNContext_Create failed");
  ctx.reset(raw_ctx);

  y.reset(N_VNew_Serial(nx, ctx.get()));
  if (!y) throw make_error("CvodeDynamics(", model.name(), "): N_VNew_Serial failed");
  N_VConst(0.0, y.get());
  yS.reset(ns, y.get());
  if (yS.get() == nullptr)
    throw make_error("CvodeDynamics(", model.name(), "): N_VCloneVectorArray failed");
  for (int j = 0; j < ns; ++j) N_VConst(0.0, yS[j]);

  mem.reset(
      CVodeCreate(options.method == CvodeOptions::Method::Adams ? CV_ADAMS : CV_BDF, ctx.get()));
  if (!mem) throw make_error("CvodeDynamics(", model.name(), "): CVodeCreate failed");
  // Before anything else, so even setup errors land here instead of on stderr.
  check(CVodeSetErrHandlerFn(mem.get(), &Workspace::err_cb, this), "CVodeSetErrHandlerFn");
  // User data must be set before CVodeSensInit, which copies it for the sensitivity RHS.
  check(CVodeSetUserData(mem.get(), this), "CVodeSetUserData");
  check(CVodeInit(mem.get(), &Workspace::rhs_cb, 0.0, y.get()), "CVodeInit");
  check(CVodeSStolerances(mem.get(), options.rtol, options.atol), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(mem.get(), options.max_steps), "CVodeSetMaxNumSteps");

  J.reset(SUNDenseMatrix(nx, nx, ctx.get()));
  if (!J) throw make_error("CvodeDynamics(", model.name(), "): SUNDenseMatrix failed");
  ls.reset(SUNLinSol_Dense(y.get(), J.get(), ctx.get()));
  if (!ls) throw make_error("CvodeDynamics(", model.name(), "): SUNLinSol_Dense failed");
  check(CVodeSetLinearSolver(mem.get(), ls.get(), J.get()), "CVodeSetLinearSolver");
  check(CVodeSetJacFn(mem.get(), &Workspace::jac_cb), "CVodeSetJacFn");

  check(CVodeSensInit(mem.get(), ns, kSensMethod, &Workspace::sens_cb, yS.get()), "CVodeSensInit");
  check(CVodeSensEEtolerances(mem.get()), "CVodeSensEEtolerances");
  check(CVodeSetSensErrCon(mem.get(), options.sensitivity_error_control ? SUNTRUE : SUNFALSE),
        "CVodeSetSensErrCon");
  check(CVodeSensToggleOff(mem.get()), "CVodeSensToggleOff");
  error_message.clear();
  warning_message.clear();
}

void CvodeDynamics::Workspace::check(int flag, const char* call) const {
  if (flag < 0)
    throw make_error("CvodeDynamics(", model.name(), "): ", call, " failed with ",
                     flag_name_of(flag), error_message.empty() ? "" : " (", error_message,
                     error_message.empty() ? "" : ")");
}

void CvodeDynamics::Workspace::record_exception(const char* where) noexcept {
  try {
    try {
      throw;
    } catch (const std::exception& e) {
      model_message = model.name() + "::" + where + " threw: " + e.what();
    } catch (...) {
      model_message = model.name() + "::" + where + " threw a non-standard exception";
    }
  } catch (...) {
    // Out of memory while recording: the flag still reports the failure.
  }
}

// Positive returns are "recoverable": CVODE retries with a smaller step and reports a failure
// flag if that does not help, instead of integrating NaNs. Negative means stop now.
int CvodeDynamics::Workspace::rhs_cb(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto& ws = *static_cast<Workspace*>(data);
  try {
    const Eigen::Map<const Vec> xv(N_VGetArrayPointer(y), ws.nx);
    Eigen::Map<Vec> fv(N_VGetArrayPointer(ydot), ws.nx);
    ws.model.rhs(t, xv, ws.u, fv);
    return all_finite(fv.data(), ws.nx) ? 0 : 1;
  } catch (...) {
    ws.record_exception("rhs");
    return -1;
  }
}

int CvodeDynamics::Workspace::jac_cb(sunrealtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix J,
                                     void* data, N_Vector, N_Vector, N_Vector) {
  auto& ws = *static_cast<Workspace*>(data);
  try {
    const Eigen::Map<const Vec> xv(N_VGetArrayPointer(y), ws.nx);
    // The dense SUNMatrix stores its columns contiguously (column-major, ld = rows).
    Eigen::Map<Mat> jm(SUNDenseMatrix_Data(J), ws.nx, ws.nx);
    ws.model.rhs_jacobians(t, xv, ws.u, jm, ws.B);
    return all_finite(jm.data(), jm.size()) ? 0 : 1;
  } catch (...) {
    ws.record_exception("rhs_jacobians");
    return -1;
  }
}

// d/dt yS_j = A yS_j (+ B e_{j-nx} for the control directions), all Ns at once so A and B are
// evaluated once per call.
int CvodeDynamics::Workspace::sens_cb(int ns, sunrealtype t, N_Vector y, N_Vector /*ydot*/,
                                      N_Vector* yS, N_Vector* ySdot, void* data, N_Vector,
                                      N_Vector) {
  auto& ws = *static_cast<Workspace*>(data);
  try {
    const Eigen::Map<const Vec> xv(N_VGetArrayPointer(y), ws.nx);
    ws.model.rhs_jacobians(t, xv, ws.u, ws.A, ws.B);
    if (!all_finite(ws.A.data(), ws.A.size()) || !all_finite(ws.B.data(), ws.B.size())) return 1;
    for (int j = 0; j < ns; ++j) {
      const Eigen::Map<const Vec> s(N_VGetArrayPointer(yS[j]), ws.nx);
      Eigen::Map<Vec> sdot(N_VGetArrayPointer(ySdot[j]), ws.nx);
      sdot.noalias() = ws.A * s;
      if (j >= ws.nx) sdot += ws.B.col(j - ws.nx);
    }
    return 0;
  } catch (...) {
    ws.record_exception("rhs_jacobians");
    return -1;
  }
}

void CvodeDynamics::Workspace::err_cb(int code, const char* module, const char* function, char* msg,
                                      void* data) {
  auto& ws = *static_cast<Workspace*>(data);
  try {
    std::string text = std::string(module ? module : "CVODES") +
                       "::" + (function ? function : "?") + ": " + (msg ? msg : "");
    // Keep the last error; a warning (e.g. "t + h = t") only when no error follows.
    if (code == CV_WARNING)
      ws.warning_message = std::move(text);
    else
      ws.error_message = std::move(text);
  } catch (...) {
  }
}

void CvodeDynamics::Workspace::run(const Vec& x, const Vec& u_in, double dt, bool with_sens,
                                   IntegrationResult& r) {
  error_message.clear();
  warning_message.clear();
  model_message.clear();
  u = u_in;
  std::copy(x.data(), x.data() + nx, N_VGetArrayPointer(y.get()));

  auto fail = [&](int flag) {
    r.ok = false;
    r.flag = flag;
    r.flag_name = flag_name_of(flag);
    r.message = !error_message.empty() ? error_message : warning_message;
    if (!model_message.empty()) r.message += (r.message.empty() ? "" : "; ") + model_message;
  };

  int flag = CVodeReInit(mem.get(), 0.0, y.get());
  if (flag < 0) return fail(flag);
  if (with_sens) {
    // yS(0) = d x(0) / d(x, u) = [I 0].
    for (int j = 0; j < ns; ++j) {
      N_VConst(0.0, yS[j]);
      if (j < nx) N_VGetArrayPointer(yS[j])[j] = 1.0;
    }
    flag = CVodeSensReInit(mem.get(), kSensMethod, yS.get());
  } else {
    flag = CVodeSensToggleOff(mem.get());
  }
  if (flag < 0) return fail(flag);
  flag = CVodeSetStopTime(mem.get(), dt);
  if (flag < 0) return fail(flag);

  sunrealtype t = 0.0;
  flag = CVode(mem.get(), dt, y.get(), &t, CV_NORMAL);
  CVodeGetNumSteps(mem.get(), &r.steps);
  CVodeGetNumRhsEvals(mem.get(), &r.rhs_evals);
  if (flag < 0) return fail(flag);
  // A right-hand side so large that the first step size underflows to 0
  // ("t + h = t") lets CVODE report success at t = 0 with the state
  // untouched; an interval it did not cross is a failure, not a result.
  sunrealtype reached = 0.0;
  if (CVodeGetCurrentTime(mem.get(), &reached) == CV_SUCCESS && !(reached >= dt * (1.0 - 1e-9))) {
    fail(CV_TOO_CLOSE);
    r.message = "CVODE stopped at t = " + shortest(reached) + " short of dt = " + shortest(dt) +
                ": its step size underflowed (a finite but huge right-hand side?)";
    return;
  }

  const double* yd = N_VGetArrayPointer(y.get());
  if (!all_finite(yd, nx)) {
    // CVODE accepted every step, yet the state overflowed: report it as the RHS's failure.
    fail(CV_RHSFUNC_FAIL);
    r.message = "state at t = " + shortest(t) + " is not finite although CVODE returned " +
                flag_name_of(flag);
    return;
  }
  r.x = Eigen::Map<const Vec>(yd, nx);

  if (with_sens) {
    flag = CVodeGetSens(mem.get(), &t, yS.get());
    if (flag < 0) return fail(flag);
    r.Fx.resize(nx, nx);
    r.Fu.resize(nx, nu);
    for (int j = 0; j < ns; ++j) {
      const Eigen::Map<const Vec> s(N_VGetArrayPointer(yS[j]), nx);
      if (!all_finite(s.data(), nx)) {
        fail(CV_RHSFUNC_FAIL);
        r.message = "sensitivity column " + std::to_string(j) + " at t = " + shortest(t) +
                    " is not finite although CVODE returned " + flag_name_of(flag);
        return;
      }
      if (j < nx)
        r.Fx.col(j) = s;
      else
        r.Fu.col(j - nx) = s;
    }
  }
  r.ok = true;
  r.flag = flag;
  r.flag_name = flag_name_of(flag);
  r.message = warning_message;
}

// --- pool ----------------------------------------------------------------------------------

/// Idle workspaces. A caller takes one (or builds a new one when all are busy), integrates
/// without holding the lock, and hands it back, so concurrent calls never share CVODE memory.
struct CvodeDynamics::Pool {
  std::mutex mutex;
  std::vector<std::unique_ptr<Workspace>> idle;

  class Lease {
   public:
    Lease(Pool& pool, std::unique_ptr<Workspace> ws) : pool_(pool), ws_(std::move(ws)) {}
    ~Lease() {
      try {
        const std::lock_guard<std::mutex> lock(pool_.mutex);
        pool_.idle.push_back(std::move(ws_));
      } catch (...) {
        // Could not grow the free list: the workspace is simply destroyed.
      }
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Workspace& operator*() const { return *ws_; }

   private:
    Pool& pool_;
    std::unique_ptr<Workspace> ws_;
  };

  Lease borrow(const ContinuousDynamics& model, const CvodeOptions& options) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!idle.empty()) {
        std::unique_ptr<Workspace> ws = std::move(idle.back());
        idle.pop_back();
        return Lease(*this, std::move(ws));
      }
    }
    return Lease(*this, std::make_unique<Workspace>(model, options));
  }
};

// --- CvodeDynamics -------------------------------------------------------------------------

CvodeDynamics::CvodeDynamics(std::shared_ptr<const ContinuousDynamics> model, double dt,
                             CvodeOptions options)
    : model_(std::move(model)), dt_(dt), options_(options), pool_(std::make_unique<Pool>()) {
  if (!model_) throw make_error("CvodeDynamics: model is null");
  if (!std::isfinite(dt_) || dt_ <= 0.0)
    throw make_error("CvodeDynamics(", model_->name(), "): dt = ", dt_, " must be finite and > 0");
  if (model_->nx() < 1 || model_->nu() < 0)
    throw make_error("CvodeDynamics(", model_->name(), "): nx = ", model_->nx(),
                     ", nu = ", model_->nu(), "; need nx >= 1 and nu >= 0");
  options_.validate();
  // One workspace up front: setup problems surface here rather than on the first step.
  pool_->idle.push_back(std::make_unique<Workspace>(*model_, options_));
}

CvodeDynamics::~CvodeDynamics() = default;

int CvodeDynamics::nx() const {
  return model_->nx();
}
int CvodeDynamics::nu() const {
  return model_->nu();
}

std::string CvodeDynamics::name() const {
  return "cvode(" + model_->name() + ", dt=" + shortest(dt_) + ")";
}

IntegrationResult CvodeDynamics::integrate(const Vec& x, const Vec& u,
                                           bool with_sensitivities) const {
  check_input(x, u);
  IntegrationResult r;
  const Pool::Lease ws = pool_->borrow(*model_, options_);
  (*ws).run(x, u, dt_, with_sensitivities, r);
  return r;
}

namespace {

[[noreturn]] void throw_failure(const std::string& model, const IntegrationResult& r, const Vec& x,
                                const Vec& u, double dt) {
  std::ostringstream os;
  os << "CvodeDynamics(" << model << "): CVODE failed with " << r.flag_name;
  if (!r.message.empty()) os << " (" << r.message << ")";
  os << " integrating x = " << format_vec(x) << ", u = " << format_vec(u)
     << " over dt = " << shortest(dt) << " after " << r.steps << " steps";
  throw IntegrationError(os.str(), r.flag, r.flag_name);
}

}  // namespace

Vec CvodeDynamics::step(const Vec& x, const Vec& u) const {
  IntegrationResult r = integrate(x, u, false);
  if (!r.ok) throw_failure(model_->name(), r, x, u, dt_);
  return std::move(r.x);
}

void CvodeDynamics::jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const {
  step_with_jacobians(x, u, Fx, Fu);
}

Vec CvodeDynamics::step_with_jacobians(const Vec& x, const Vec& u, Mat& Fx, Mat& Fu) const {
  IntegrationResult r = integrate(x, u, true);
  if (!r.ok) throw_failure(model_->name(), r, x, u, dt_);
  Fx = std::move(r.Fx);
  Fu = std::move(r.Fu);
  return std::move(r.x);
}

}  // namespace lookahead
