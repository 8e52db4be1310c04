#include "simulate/controller_spec.h"

#include <algorithm>
#include <cctype>

#include "derrick/control/pi_controller.h"

namespace derrick::app {
namespace {

std::string Upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

double Gain(const ControllerSpec& s, const std::string& key) {
  for (size_t i = 0; i < s.gain_keys.size(); ++i) {
    if (s.gain_keys[i] == key) return s.gains[i];
  }
  return 0.0;
}

}  // namespace

ControllerSpec ReadControllerSpec(const JobTable& t, LoopKind) {
  ControllerSpec s;
  s.type = t.Choice("type", {"none", "pi"}, "pi");
  s.label = t.String("label", Upper(s.type));
  s.torque_max = t.Positive("torque_max", 0.0, true);
  s.feedforward = t.Bool("feedforward", true);
  if (s.type == "pi") {
    s.gain_keys = {"kp", "ki"};
    s.gains = {t.Number("kp"), t.Number("ki", 0.0)};
  }
  return s;
}

AnyLoopController MakeLoopController(const ControllerSpec& s, const LoopContext& c) {
  if (s.type == "pi") {
    return AnyLoopController(s.label, control::PiController<double>(
                                          control::PiGains<double>{Gain(s, "kp"), Gain(s, "ki"), c.torque_max},
                                          c.sample_time));
  }
  return AnyLoopController();
}

std::string ControllerHelp() {
  return "  type = \"pi\" | \"none\"; label = \"PI\"; torque_max = 0 (N.m, 0: the rig's actuator limit);\n"
         "  feedforward = true (drawworks: add the static holding torque of (3.19))\n"
         "  pi: kp (N.m per rad/s or per m/s), ki = 0 (N.m per rad or per m)\n";
}

}  // namespace derrick::app
