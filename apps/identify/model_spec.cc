#include "identify/model_spec.h"

#include "derrick/input_error.h"

namespace derrick::app {
namespace {

identification::OeOrders ReadOrders(const JobTable& t, const std::string& suffix) {
  // Each order checked at its own key (ValidateOeOrders's ranges), so the message points at the
  // line that is wrong and names the place once.
  auto order = [&](const std::string& key, int fallback, int lowest) {
    const int64_t v = t.Integer(key, fallback);
    if (v < lowest || v > 50) t.Fail(key, "expected an integer in " + std::to_string(lowest) + "..50, got " + std::to_string(v));
    return static_cast<int>(v);
  };
  identification::OeOrders o;
  o.nb = order("nb" + suffix, 2, 1);
  o.nf = order("nf" + suffix, 2, 0);
  o.nk = order("nk" + suffix, 1, 0);
  identification::ValidateOeOrders(o, t.Where());
  return o;
}

identification::NonlinearitySpec ReadNonlinearity(const JobTable& t, const std::string& key, const std::string& fallback) {
  const std::string text = t.String(key, fallback);
  try {
    return identification::ParseNonlinearity(text, t.Where(key));
  } catch (const InputError& e) {
    t.Fail(key, e.what());
  }
  return {};
}

}  // namespace

std::vector<ModelSpec> ReadModels(const JobTable& root) {
  std::vector<ModelSpec> out;
  for (const JobTable& t : root.TableArray("model")) {
    ModelSpec m;
    m.name = ReadFileSafeName(t, "name");
    m.type = t.Choice("type", {"oe", "hw", "wh"}, "oe");
    m.orders = ReadOrders(t, "");
    if (m.type == "hw") {
      m.input = ReadNonlinearity(t, "input", "pwlinear(10)");
      m.output = ReadNonlinearity(t, "output", "unitgain");
    } else if (m.type == "wh") {
      m.middle = ReadNonlinearity(t, "nonlinearity", "pwlinear(10)");
      m.second = ReadOrders(t, "2");
    }
    for (const ModelSpec& other : out) {
      if (other.name == m.name) t.Fail("name", "two models are named '" + m.name + "'");
    }
    out.push_back(m);
  }
  if (out.empty()) root.Fail({}, "an identify job needs at least one [[model]]");
  return out;
}

}  // namespace derrick::app
