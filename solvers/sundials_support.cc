#include "solvers/sundials_support.h"

#include <cstdlib>
#include <sstream>

#if SUNDIALS_VERSION_MAJOR >= 7
#include <sundials/sundials_logger.h>
#endif

namespace geo::sundials {

int create_context(SUNContext* ctx) {
#if SUNDIALS_VERSION_MAJOR >= 7
  return SUNContext_Create(SUN_COMM_NULL, ctx);
#else
  return SUNContext_Create(nullptr, ctx);
#endif
}

#if SUNDIALS_VERSION_MAJOR >= 7
int route_errors(SUNContext ctx, SUNErrHandlerFn handler, void* user_data) {
  SUNErrCode code = SUNContext_ClearErrHandlers(ctx);
  if (code == SUN_SUCCESS) code = SUNContext_PushErrHandler(ctx, handler, user_data);
  // The logger writes warnings to stdout unless given a file ("" keeps the current one); with
  // SUNDIALS_LOGGING_LEVEL below warnings this opens nothing and returns success.
  SUNLogger logger = nullptr;
  if (code == SUN_SUCCESS) code = SUNContext_GetLogger(ctx, &logger);
  if (code == SUN_SUCCESS && logger != nullptr)
    code = SUNLogger_SetWarningFilename(logger, "/dev/null");
  return code;
}
#endif

std::string take_flag_name(char* name, const char* unknown) {
  std::string text = name != nullptr ? name : unknown;
  std::free(name);
  return text;
}

void record_error(std::string& last_error, const char* default_module, const char* module,
                  const char* function, const char* msg) {
  last_error.assign(module != nullptr ? module : default_module);
  last_error.append(function != nullptr ? std::string("::") + function : "");
  last_error.append(": ").append(msg != nullptr ? msg : "");
}

std::string setup_failure(const char* solver, const char* what, const std::string& flag_name,
                          const std::string& last_error) {
  std::string message = std::string(solver) + " set-up failed: " + what;
  if (!flag_name.empty()) message += " returned " + flag_name;
  if (!last_error.empty()) message += " (" + last_error + ")";
  return message;
}

std::optional<IntegrationResult> reject_call(const char* solver, std::span<const double> t_out,
                                             const std::string& size_error, VecIn y) {
  IntegrationResult result;
  result.t_reached = t_out.empty() ? 0.0 : t_out.front();
  std::ostringstream msg;
  if (t_out.size() < 2 || !(t_out.back() > t_out.front())) {
    msg << solver << " needs at least two increasing output times";
  } else if (!size_error.empty()) {
    msg << size_error;
  }
  for (size_t i = 1; i < t_out.size() && msg.tellp() == 0; ++i) {
    if (!(t_out[i] >= t_out[i - 1])) msg << solver << ": output times must not decrease";
  }
  if (msg.tellp() != 0) {
    result.status = IntegrationStatus::kStepFailed;
    result.message = msg.str();
    return result;
  }
  if (!y.allFinite()) {
    result.status = IntegrationStatus::kNonFinite;
    result.message = std::string(solver) + ": the initial state is not finite";
    return result;
  }
  return std::nullopt;
}

bool report_output(OdeSystem& ode, OdeObserver& observer, int index, double t, VecIn y, VecOut ydot,
                   long& rhs_calls, IntegrationResult& result) {
  const int code = ode.rhs(t, y, ydot);
  ++rhs_calls;
  if (code != 0) {
    std::ostringstream text;
    text << "right-hand side failed (code " << code << ") at output t = " << t;
    result.status = IntegrationStatus::kRhsFailed;
    result.message = text.str();
    return false;
  }
  if (!ydot.allFinite()) {
    std::ostringstream text;
    text << "right-hand side became non-finite at output t = " << t;
    result.status = IntegrationStatus::kNonFinite;
    result.message = text.str();
    return false;
  }
  observer.at(index, t, y, ydot);
  return true;
}

}  // namespace geo::sundials
