#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <type_traits>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>
#include <Eigen/Core>

#include "solvers/integrator.h"

/// The plumbing the SUNDIALS integrators (solvers/cvode.cc, solvers/arkode.cc) share: owners of
/// the SUNDIALS objects, views of serial vectors, flag names, error and set-up messages, the
/// checks of a call's arguments and the observer's output.
///
/// SUNDIALS 6 and 7 are both accepted; where their interfaces differ the code branches on
/// SUNDIALS_VERSION_MAJOR. 6 reports errors to a handler set on each integrator
/// (CVodeSetErrHandlerFn, ERKStepSetErrHandlerFn, both removed in 7); 7 to the handlers of the
/// context (route_errors()). Only the 6 branch is compiled and tested here (SUNDIALS 6.4).
namespace geo::sundials {

/// A new context for the calls of one thread, without a communicator (SUNDIALS 6 takes a void*
/// NULL, 7 SUN_COMM_NULL). 0 on success, with the context in *ctx.
int create_context(SUNContext* ctx);

#if SUNDIALS_VERSION_MAJOR >= 7
/// SUNDIALS 7: the context's errors go to `handler` with `user_data` only, in place of the
/// default handler, which prints them; the logger's warnings (CV_WARNING, ARK_WARNING: nothing
/// ends on one) go to /dev/null rather than to standard output. Library code prints nothing.
/// 0 on success.
int route_errors(SUNContext ctx, SUNErrHandlerFn handler, void* user_data);
#endif

// Owners of the SUNDIALS objects: each is released exactly once, whatever path leaves.
struct ContextFree {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;

/// The data of a serial vector (every vector here is one), without a call per access.
inline Eigen::Map<Eigen::VectorXd> view(N_Vector v) {
  return {NV_DATA_S(v), static_cast<Eigen::Index>(NV_LENGTH_S(v))};
}

/// A right-hand side's guard against a non-finite state or derivative at t: the first such t
/// into (seen, seen_t), and 1, SUNDIALS's recoverable failure, so that the integrator's flag
/// names what followed.
inline int reject_non_finite(bool& seen, double& seen_t, double t) {
  if (!seen) {
    seen = true;
    seen_t = t;
  }
  return 1;
}

/// A return flag's name as SUNDIALS allocates it for the caller (CVodeGetReturnFlagName,
/// ERKStepGetReturnFlagName), freed here; `unknown` when there is none.
std::string take_flag_name(char* name, const char* unknown);

/// The error handler's text, "module::function: msg", into `last_error`; `default_module` when
/// SUNDIALS names none.
void record_error(std::string& last_error, const char* default_module, const char* module,
                  const char* function, const char* msg);

/// "<solver> set-up failed: <what>", then " returned <flag_name>" unless flag_name is empty and
/// " (<last_error>)" unless that is.
std::string setup_failure(const char* solver, const char* what, const std::string& flag_name,
                          const std::string& last_error);

/// The result of a call of integrate() that cannot start, or nullopt when it can: fewer than two
/// output times or a last not after the first, the state's size (`size_error`, empty when it
/// fits), output times that decrease (all kStepFailed, in this order), or a non-finite initial
/// state (kNonFinite). `solver` ("cvode") begins each message.
std::optional<IntegrationResult> reject_call(const char* solver, std::span<const double> t_out,
                                             const std::string& size_error, VecIn y);

/// Output `index` at t: F(t, y) into ydot, then both to the observer; one more evaluation in
/// `rhs_calls`. False, with `result`'s status and message, when F fails or is not finite.
bool report_output(OdeSystem& ode, OdeObserver& observer, int index, double t, VecIn y, VecOut ydot,
                   long& rhs_calls, IntegrationResult& result);

}  // namespace geo::sundials
