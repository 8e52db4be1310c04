#include "ipopt_application.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace derrick::solvers {

std::unique_lock<std::mutex> LockIpopt() {
  static std::mutex mutex;
  return std::unique_lock<std::mutex>(mutex);
}

Ipopt::SmartPtr<Ipopt::IpoptApplication> MakeIpoptApplication() {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");  // no banner on stdout
  app->Options()->SetIntegerValue("print_level", 0);
  // An empty file name: do not read a stray ipopt.opt from the working directory.
  const Ipopt::ApplicationReturnStatus status = app->Initialize("");
  if (status != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt cannot initialise: " + DescribeIpoptStatus(status));
  return app;
}

std::string DescribeIpoptStatus(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "solved";
    case Ipopt::Solved_To_Acceptable_Level: return "solved to an acceptable level";
    case Ipopt::Infeasible_Problem_Detected: return "locally infeasible";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "search direction became too small";
    case Ipopt::Diverging_Iterates: return "iterates diverge";
    case Ipopt::User_Requested_Stop: return "stopped by the caller (an evaluation or time limit)";
    case Ipopt::Feasible_Point_Found: return "feasible point found";
    case Ipopt::Maximum_Iterations_Exceeded: return "iteration limit reached";
    case Ipopt::Restoration_Failed: return "restoration phase failed";
    case Ipopt::Error_In_Step_Computation: return "error in step computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "CPU time limit reached";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "not enough degrees of freedom";
    case Ipopt::Invalid_Problem_Definition: return "invalid problem definition";
    case Ipopt::Invalid_Option: return "invalid option";
    case Ipopt::Invalid_Number_Detected: return "invalid number detected";
    default: return "internal error";
  }
}

double FinalNlpError(Ipopt::SolverReturn status, Ipopt::IpoptCalculatedQuantities* cq) {
  switch (status) {
    case Ipopt::SUCCESS:
    case Ipopt::MAXITER_EXCEEDED:
    case Ipopt::CPUTIME_EXCEEDED:
    case Ipopt::STOP_AT_TINY_STEP:
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
    case Ipopt::LOCAL_INFEASIBILITY:
    case Ipopt::USER_REQUESTED_STOP:
    case Ipopt::FEASIBLE_POINT_FOUND:
    case Ipopt::DIVERGING_ITERATES:
    case Ipopt::RESTORATION_FAILURE:
      break;
    default:
      return -1.0;
  }
  if (!cq) return -1.0;
  const double error = cq->curr_nlp_error();
  return std::isfinite(error) ? error : -1.0;
}

std::string DescribeKktError(double error, double tol) {
  if (!(error >= 0.0)) return "";
  std::ostringstream os;
  os.precision(3);
  os << ", KKT error " << error << (error <= tol ? " <= " : " > ") << tol;
  return os.str();
}

}  // namespace derrick::solvers
