#include "identify/model_spec.h"

#include "derrick/input_error.h"

namespace derrick::app {
namespace {

identification::OeOrders ReadOrders(const JobTable& t, const std::string& suffix) {
  identification::OeOrders o;
  o.nb = static_cast<int>(t.Integer("nb" + suffix, 2));
  o.nf = static_cast<int>(t.Integer("nf" + suffix, 2));
  o.nk = static_cast<int>(t.Integer("nk" + suffix, 1));
  try {
    identification::ValidateOeOrders(o, t.Where("nb" + suffix));
  } catch (const InputError& e) {
    t.Fail("nb" + suffix, e.what());
  }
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
