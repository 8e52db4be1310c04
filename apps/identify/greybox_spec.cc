#include "identify/greybox_spec.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "derrick/identification/expression_model.h"
#include "derrick/identification/rig_plant_greybox_model.h"
#include "derrick/identification/torsional_rig_model.h"
#include "derrick/input_error.h"
#include "derrick/io/preprocessing.h"
#include "derrick/io/state_segments.h"
#include "derrick/model/rig_params.h"
#include "derrick/number_format.h"
#include "derrick/text_excerpt.h"
#include "derrick/units/units.h"
#include "job/experiment_spec.h"
#include "job/greybox_model_json.h"
#include "job/rig_spec.h"
#include "job/first_repeat.h"

namespace derrick::app {
namespace {

namespace id = identification;
using solvers::BoundedParameter;

// A parameter of the rig's physics fixed, started or bounded outside what it can physically be
// (a negative mass, a bound letting a damping go negative): the same values in [rig.override]
// were refused, and here they fitted with exit 0.
std::string Unphysical(const id::GreyBoxQuantity& q, double value) {
  return FormatNumber(value, 6) + " " + q.unit + " is not physical: expected " + id::PhysicalRangeText(q.range) + " (" +
         q.meaning + ")";
}

// A parameter as the job gives it: a number or {value} (fixed), or {initial, lower, upper, scale}.
std::pair<BoundedParameter, bool> ReadParameter(const JobTable& params, const id::GreyBoxQuantity& q) {
  BoundedParameter b;
  b.name = q.name;
  if (params.TypeOf(q.name) == "number") {
    b.initial = params.Number(q.name);
    if (!id::InPhysicalRange(q.range, b.initial)) params.Fail(q.name, Unphysical(q, b.initial));
    return {b, false};
  }
  const JobTable t = params.Table(q.name);
  if (t.Has("value")) {
    b.initial = t.Number("value");
    if (!id::InPhysicalRange(q.range, b.initial)) t.Fail("value", Unphysical(q, b.initial));
    return {b, false};
  }
  b.initial = t.Number("initial");
  if (!id::InPhysicalRange(q.range, b.initial)) t.Fail("initial", Unphysical(q, b.initial));
  // Unbounded below by the job, a physical parameter is bounded by its range: at 0 for a damping,
  // a millionth of its start for a mass (the fit must not reach a massless hook).
  const double physical_floor = q.range == id::PhysicalRange::kNonNegative ? 0.0
                                : q.range == id::PhysicalRange::kPositive  ? 1e-6 * b.initial
                                                                           : -1e300;
  b.lower = t.Number("lower", physical_floor);
  if (!id::InPhysicalRange(q.range, b.lower)) {
    t.Fail("lower", Unphysical(q, b.lower) + ": the fit could take it there");
  }
  b.upper = t.Number("upper", 1e300);
  t.RequireOrdered("lower", b.lower, "upper", b.upper, q.unit);
  if (b.initial < b.lower || b.initial > b.upper) t.Fail("initial", "must lie within [lower, upper]");
  const double typical = std::max({std::abs(b.initial), b.lower > -1e299 ? std::abs(b.lower) : 0.0,
                                   b.upper < 1e299 ? std::abs(b.upper) : 0.0});
  b.scale = t.Positive("scale", std::max(std::abs(b.initial), 1e-3 * (typical > 0 ? typical : 1.0)));
  return {b, true};
}

// The torsional rig with every law of `laws` under every scaling of `scalings`.
void ReadRigLaws(const JobTable& gb, GreyBoxJob& g) {
  const std::vector<std::string> scalings =
      gb.Has("scalings") ? gb.Strings("scalings") : std::vector<std::string>{"constant"};
  if (scalings.empty()) gb.Fail("scalings", "name at least one: \"constant\", \"wob\"");
  if (const auto twice = FirstRepeat(scalings)) gb.Fail("scalings", "'" + *twice + "' is listed twice: each scaling is fitted once");
  for (const std::string& sc : scalings) {
    if (sc != "constant" && sc != "wob") gb.Fail("scalings", "expected \"constant\" or \"wob\", got \"" + sc + "\"");
  }
  const id::StickModel stick =
      gb.Choice("stick", {"switch", "smooth"}, "switch") == "smooth" ? id::StickModel::kSmooth : id::StickModel::kSwitch;
  const int elements = gb.Int("elements", 1);
  if (elements < 1 || elements > 100) gb.Fail("elements", "must be in 1 ... 100");
  std::vector<std::string> law_names = gb.Strings("laws");
  if (law_names.empty()) gb.Fail("laws", "name at least one bit law");
  // Each law is one model of models.json, which simulate reads by name: two of one name were
  // fitted and written, and the file then refused.
  if (const auto twice = FirstRepeat(law_names)) gb.Fail("laws", "'" + *twice + "' is listed twice: each law is fitted once");
  for (const std::string& sc : scalings) {
    for (const std::string& n : law_names) {
      LawSpec l;
      try {
        l.law = id::ParseBitLaw(n);
      } catch (const InputError& e) {
        gb.Fail("laws", e.what());
      }
      l.scaling = sc == "wob" ? id::BitLawScaling::kWob : id::BitLawScaling::kConstant;
      l.label = n + (sc == "wob" ? "*wob" : "");
      l.model = id::MakeTorsionalRigModel(l.law, l.scaling, stick, elements);
      l.source = TorsionalRigSource(l.law, l.scaling, stick, elements);
      g.laws.push_back(std::move(l));
    }
  }
}

// One of derrick's rig plants (hoist, torsional, drilling) on a rig preset, the keys of
// [greybox.parameters] its free (or job-set) rig parameters.
LawSpec ReadRigPlantModel(const JobTable& gb, id::RigPlantKind kind) {
  model::RigParams rig;
  const std::string preset = gb.String("rig", "prototype");
  try {
    rig = model::RigPreset(preset);
  } catch (const InputError& e) {
    gb.Fail("rig", e.what());
  }
  id::RigPlantOptions o;
  // As [rig] pipes: a whole number the drawworks can hold (1.5 and 2000 fitted with exit 0).
  o.pipes = ReadPipeCount(gb, "pipes", gb.Positive("pipes", 0.0, true), rig);
  o.ideal_actuators = gb.Bool("ideal_actuator", false);
  if (kind != id::RigPlantKind::kHoist) {
    o.elements = gb.Int("elements", 1);
    if (o.elements < 1 || o.elements > 100) gb.Fail("elements", "must be in 1 ... 100");
  }
  LawSpec l;
  l.label = id::ToString(kind);
  const std::vector<std::string> keys = gb.Table("parameters").Keys();
  try {
    l.model = id::MakeRigPlantGreyBoxModel(kind, rig, o, keys);
  } catch (const InputError& e) {
    gb.Fail("parameters", e.what());
  }
  l.source = RigPlantSource(kind, preset, o, keys);
  return l;
}

// A model written in the job: states are the keys of [greybox.equations] (their derivatives),
// inputs and outputs the keys of inputs and outputs (mapped to channels), parameters the keys of
// [greybox.parameters], in file order; [greybox.output_equations] gives each output; units = {...}.
LawSpec ReadExpressionModel(const JobTable& gb) {
  id::ExpressionModelSpec spec;
  spec.name = "expression";
  const JobTable eq = gb.Table("equations");
  const JobTable out_eq = gb.Table("output_equations");
  const std::optional<JobTable> units = gb.OptionalTable("units");
  auto quantity = [&](const std::string& name, const std::string& meaning) {
    const std::string unit = units && units->Has(name) ? units->String(name) : "";
    // The equations work on the data in SI (the readers convert it), so the label is an SI unit.
    if (!unit.empty() && !derrick::units::IsSiUnitString(unit)) {
      units->Fail(name, "'" + Excerpt(unit) + "' is not an SI unit derrick knows (m, m/s, N.m, rad/s, V, 1, ...): the "
                        "equations see the data in SI");
    }
    return id::GreyBoxQuantity{name, unit, meaning};
  };
  const std::optional<JobTable> defs = gb.OptionalTable("definitions");
  if (defs) {
    for (const std::string& k : defs->Keys()) spec.definitions.emplace_back(k, defs->String(k));
  }
  for (const std::string& k : eq.Keys()) {
    spec.states.push_back(quantity(k, "state"));
    spec.derivatives.push_back(eq.String(k));
  }
  for (const std::string& k : gb.Table("inputs").Keys()) spec.inputs.push_back(quantity(k, "input"));
  for (const std::string& k : gb.Table("parameters").Keys()) spec.parameters.push_back(quantity(k, "parameter"));
  for (const std::string& k : gb.Table("outputs").Keys()) {
    spec.outputs.push_back(quantity(k, "output"));
    if (!out_eq.Has(k)) out_eq.Fail({}, "give the expression of the output '" + k + "'");
    spec.output_expressions.push_back(out_eq.String(k));
  }
  if (spec.states.empty()) eq.Fail({}, "declare at least one state: name = \"its derivative\"");
  LawSpec l;
  l.label = "expression";
  try {
    id::ExpressionSymbols(spec);
  } catch (const id::ExpressionError& e) {
    gb.Fail("parameters", e.what());
  }
  try {
    l.model = id::MakeExpressionModel(spec);
    l.source = ExpressionSource(spec);
  } catch (const id::ExpressionModelError& e) {
    using Part = id::ExpressionModelError::Part;
    const int i = e.index();
    const JobTable& t = e.part() == Part::kOutput ? out_eq : e.part() == Part::kDerivative ? eq : *defs;
    const std::string key = e.part() == Part::kOutput       ? spec.outputs[i].name
                            : e.part() == Part::kDerivative ? spec.states[i].name
                                                            : spec.definitions[i].first;
    const std::string& text = e.part() == Part::kOutput       ? spec.output_expressions[i]
                              : e.part() == Part::kDerivative ? spec.derivatives[i]
                                                              : spec.definitions[i].second;
    t.Fail(key, "column " + std::to_string(e.column()) + " of \"" + ExcerptAround(text, e.column()) + "\": " + e.what());
  }
  return l;
}

}  // namespace

GreyBoxJob ReadGreyBoxJob(const JobFile& job) {
  const JobTable root = job.root();
  GreyBoxJob g;
  g.name = ReadFileSafeName(root, "name");
  g.description = root.String("description", "");
  const JobTable gb = root.Table("greybox");
  const std::string model_kind =
      gb.Choice("model", {"torsional_rig", "expression", "hoist", "torsional", "drilling"}, "torsional_rig");
  const bool expression = model_kind != "torsional_rig";  // a single model, no law family
  g.substeps = gb.Int("substeps", 1);
  g.skip = gb.Int("skip", 0);
  g.init_samples = gb.Int("init_samples", 0);
  g.starts = gb.Int("starts", 1);
  g.seed = gb.Seed("seed", 1);
  g.max_iterations = gb.Int("max_iterations", 100);
  if (g.substeps < 1 || g.substeps > 1000) gb.Fail("substeps", "must be in 1 ... 1000");
  if (g.skip < 0) gb.Fail("skip", "must be >= 0");
  if (g.init_samples < 0) gb.Fail("init_samples", "must be >= 0");
  if (g.starts < 1 || g.starts > 1000) gb.Fail("starts", "must be in 1 ... 1000");
  if (g.max_iterations < 1) gb.Fail("max_iterations", "must be >= 1");
  g.stick_threshold = gb.PositiveQuantity("stick_threshold", "rad/s", 0.1047, true);
  g.split = gb.PositiveQuantity("split", "s", 0.0, true);
  g.monte_carlo = gb.Int("monte_carlo", 0);
  if (g.monte_carlo < 0 || g.monte_carlo == 1 || g.monte_carlo > 10000) {
    gb.Fail("monte_carlo", "must be 0 (off) or 2 ... 10000 refits");
  }
  if (model_kind == "hoist" || model_kind == "torsional" || model_kind == "drilling") {
    g.laws.push_back(ReadRigPlantModel(gb, id::ParseRigPlantKind(model_kind)));
    g.rig_preset = gb.String("rig", "prototype");
    g.pipes = gb.Positive("pipes", 0.0, true);
  } else if (expression) {
    g.laws.push_back(ReadExpressionModel(gb));
  } else {
    ReadRigLaws(gb, g);
  }
  const id::GreyBoxSignature& sig = g.laws.front().model->signature();
  const JobTable params = gb.Table("parameters");
  for (LawSpec& l : g.laws) {
    for (const id::GreyBoxQuantity& q : l.model->signature().parameters) {
      if (!params.Has(q.name)) {
        params.Fail({}, "the law '" + l.label + "' needs the parameter '" + q.name + "' [" + q.unit +
                            "] (" + q.meaning + ")");
      }
      const auto [b, free] = ReadParameter(params, q);
      l.parameters.push_back(b);
      l.free.push_back(free);
    }
  }

  if (!expression && g.laws.front().model->signature().name.rfind("torsional_rig", 0) == 0) {
    // A parameter of another law or scaling than the job fits was "unknown key", though the key is
    // right: say whose it is.
    for (const std::string& key : params.Keys()) {
      bool used = false;
      for (const LawSpec& l : g.laws) {
        for (const id::GreyBoxQuantity& q : l.model->signature().parameters) used = used || q.name == key;
      }
      if (used) continue;
      // The job's own laws first, so that what differs is named (the scaling, the elements), then
      // the others: "decay" is Karnopp's whatever the scaling.
      std::vector<std::string> laws;
      for (const LawSpec& l : g.laws) laws.push_back(id::ToString(l.law));
      for (const char* law : {"karnopp", "coulomb", "coulomb_viscous", "stribeck"}) laws.push_back(law);
      for (const std::string& law : laws) {
        const bool own = std::any_of(g.laws.begin(), g.laws.end(), [&](const LawSpec& l) { return id::ToString(l.law) == law; });
        for (const auto& [scaling, name] : {std::pair{id::BitLawScaling::kConstant, "constant"}, std::pair{id::BitLawScaling::kWob, "wob"}}) {
          for (int elements : {1, 2}) {
            const auto other = id::MakeTorsionalRigModel(id::ParseBitLaw(law), scaling, id::StickModel::kSwitch, elements);
            const auto& qs = other->signature().parameters;
            if (std::none_of(qs.begin(), qs.end(), [&](const id::GreyBoxQuantity& q) { return q.name == key; })) continue;
            const std::string fix = !own ? "add the law \"" + law + "\" to laws"
                                    : elements > 1 ? "set elements > 1"
                                                   : std::string("add \"") + name + "\" to scalings";
            params.Fail(key, "is a parameter of the law \"" + law + "\" with scaling \"" + name + "\"" +
                                 (elements > 1 ? " and elements > 1" : "") + ", which this job does not fit: remove it, or " + fix);
          }
        }
      }
    }
  }

  const JobTable in = gb.Table("inputs");
  for (const id::GreyBoxQuantity& q : sig.inputs) g.inputs.push_back(in.String(q.name, ""));
  if (!expression && g.inputs[0].empty()) in.Fail("top_speed", "map the model's top_speed to a channel of the data");
  bool needs_wob = false;
  for (const LawSpec& l : g.laws) needs_wob = needs_wob || (!expression && l.scaling == id::BitLawScaling::kWob);
  if (needs_wob && g.inputs[1].empty()) in.Fail("wob", "the scaling \"wob\" needs the weight on bit: map it to a channel");
  const JobTable out = gb.Table("outputs");
  const std::optional<JobTable> noise = gb.OptionalTable("noise");
  bool any_output = false;
  for (const id::GreyBoxQuantity& q : sig.outputs) {
    OutputMap m;
    m.channel = out.String(q.name, "");
    // An output written without a unit (an expression model without `units`) has its noise in
    // the output's own numbers.
    if (noise && noise->Has(q.name)) m.noise = q.unit.empty() ? noise->Positive(q.name) : noise->PositiveQuantity(q.name, q.unit);
    any_output = any_output || !m.channel.empty();
    g.outputs.push_back(m);
  }
  if (!any_output) out.Fail({}, "map at least one model output to a measured channel");
  // A channel both driving the model and measuring it fits the model to its own input.
  for (size_t j = 0; j < sig.outputs.size(); ++j) {
    for (size_t i = 0; i < sig.inputs.size(); ++i) {
      if (!g.outputs[j].channel.empty() && g.outputs[j].channel == g.inputs[i]) {
        out.Fail(sig.outputs[j].name, "the channel '" + g.inputs[i] + "' is also the input '" + sig.inputs[i].name +
                                          "': an output must be measured, not fed in");
      }
    }
  }

  const JobTable states = gb.Table("initial_state");
  const std::optional<JobTable> bounds = gb.OptionalTable("initial_state_bounds");
  for (const id::GreyBoxQuantity& q : sig.states) {
    StateSpec s;
    if (states.TypeOf(q.name) == "number") {
      s.how = StateSpec::How::kValue;
      s.value = states.Number(q.name);
    } else {
      const std::string how = states.Choice(q.name, {"fit", "data"}, "fit");
      s.how = how == "fit" ? StateSpec::How::kFit : StateSpec::How::kData;
      if (s.how == StateSpec::How::kData) {
        const int o = id::GreyBoxSignature::IndexOf(sig.outputs, q.name);
        if (o < 0 || g.outputs[o].channel.empty()) {
          states.Fail(q.name, "\"data\" takes the state from the measured output of the same name, which is not mapped");
        }
      }
      if (s.how == StateSpec::How::kFit) {
        if (!bounds || !bounds->Has(q.name)) {
          gb.Fail("initial_state_bounds", "a fitted initial state needs {initial, lower, upper} for '" + q.name + "'");
        }
        s.bounds = ReadParameter(*bounds, q).first;
      }
    }
    g.states.push_back(s);
  }

  std::vector<std::string> names;
  for (const JobTable& t : root.TableArray("experiment")) {
    GreyBoxExperiment e;
    e.name = ReadUniqueFileSafeName(t, "name", names);
    e.role = t.Choice("role", {"estimation", "validation"}, "estimation");
    e.data = LoadDataset(t);
    // channels = {u = "uVal"}: this record names a model quantity's column otherwise than the job's map.
    const std::optional<JobTable> own = t.OptionalTable("channels");
    if (own) {
      for (const std::string& k : own->Keys()) {
        if (id::GreyBoxSignature::IndexOf(sig.inputs, k) < 0 && id::GreyBoxSignature::IndexOf(sig.outputs, k) < 0) {
          own->Fail(k, "is not an input or output of the model");
        }
        e.channels[k] = own->String(k);
      }
    }
    std::vector<std::string> used;
    std::vector<std::pair<std::string, std::string>> fed;  // (input, channel) of this record
    for (size_t i = 0; i < g.inputs.size(); ++i) {
      const std::string& c = e.channels.count(sig.inputs[i].name) ? e.channels[sig.inputs[i].name] : g.inputs[i];
      if (c.empty()) continue;
      UseChannel(own && e.channels.count(sig.inputs[i].name) ? *own : in, sig.inputs[i].name, c, e.data, sig.inputs[i].unit);
      used.push_back(c);
      fed.emplace_back(sig.inputs[i].name, c);
    }
    for (size_t j = 0; j < g.outputs.size(); ++j) {
      if (g.outputs[j].channel.empty()) continue;
      const bool renamed = e.channels.count(sig.outputs[j].name) > 0;
      const std::string& c = renamed ? e.channels[sig.outputs[j].name] : g.outputs[j].channel;
      const JobTable& where = own && renamed ? *own : out;
      UseChannel(where, sig.outputs[j].name, c, e.data, sig.outputs[j].unit);
      // The same rule as the job's own map above, for this record's channels: u = "y" fitted the
      // model to its own input, exit 0.
      for (const auto& [input, channel] : fed) {
        if (channel != c) continue;
        const bool input_renamed = own && e.channels.count(input);
        (input_renamed ? *own : where)
            .Fail(input_renamed ? input : sig.outputs[j].name,
                  "the channel '" + c + "' drives the input '" + input + "' and measures the output '" +
                      sig.outputs[j].name + "' of this record: an output must be measured, not fed in");
      }
      used.push_back(c);
    }
    // states = {file, codes, min_samples}: every run of rows in one of those rig states is a record.
    std::vector<io::Dataset> pieces;
    // A physical model's states and inputs are the rig's own quantities (a WOB of 0 is no WOB, a
    // speed is about 0, not about its mean): a detrended record was fitted to deviations, exit 0.
    if (model_kind != "expression" && t.Has("detrend") && t.String("detrend") != "none") {
      t.Fail("detrend", "a physical model is fitted to the rig's own quantities, not to their deviations from a trend: "
                        "remove detrend (an expression model written in deviations may take it)");
    }
    if (const std::optional<JobTable> st = t.OptionalTable("states")) {
      if (t.Has("segment")) t.Fail("segment", "give either segment or states, not both");
      // rows counted the rows of each state run, not the file's (rows = [300, 400] fitted the
      // file's rows 500 to 600): the two cuts do not combine.
      if (t.Has("rows")) t.Fail("rows", "give either rows or states, not both");
      std::vector<long> codes;
      try {
        codes = io::ReadStateCodes(st->InputFile("file"));
      } catch (const InputError& err) {
        st->Fail("file", err.what());
      }
      if (codes.size() != e.data.rows()) {
        st->Fail("file", "holds " + std::to_string(codes.size()) + " codes for the data's " +
                             std::to_string(e.data.rows()) + " rows (expected one per row)");
      }
      std::vector<long> wanted;
      for (int64_t c : st->Integers("codes")) wanted.push_back(static_cast<long>(c));
      const int64_t min_samples = st->Integer("min_samples", 100);
      if (min_samples < 2) st->Fail("min_samples", "must be >= 2");
      const auto runs = io::StateRuns(codes, wanted, static_cast<std::size_t>(min_samples));
      if (runs.empty()) st->Fail("codes", "no run of at least min_samples rows is in these rig states");
      for (const auto& [first, last] : runs) pieces.push_back(io::SelectSegment(e.data, e.data.index[first], e.data.index[last]));
    } else {
      pieces.push_back(std::move(e.data));
    }
    for (size_t piece = 0; piece < pieces.size(); ++piece) {
      GreyBoxExperiment one;
      one.name = pieces.size() == 1 ? e.name : e.name + "_" + std::to_string(piece + 1);
      one.role = e.role;
      one.channels = e.channels;
      one.data = std::move(pieces[piece]);
      one.spikes = PrepareDataset(t, one.data, used);
      if (static_cast<int>(one.data.rows()) < std::max(g.skip, g.init_samples) + 10) {
        t.Fail({}, "fewer than skip/init_samples + 10 samples after preprocessing");
      }
      g.experiments.push_back(std::move(one));
    }
  }
  bool estimation = false;
  for (const auto& e : g.experiments) estimation = estimation || e.role == "estimation";
  if (!estimation) root.Fail("experiment", "a grey-box job needs an [[experiment]] with role = \"estimation\"");
  for (const auto& e : g.experiments) {
    if (std::abs(e.data.sample_time - g.experiments[0].data.sample_time) > 1e-9 * e.data.sample_time) {
      root.Fail("experiment", "experiment '" + e.name + "' has another sample time than '" + g.experiments[0].name + "'");
    }
  }
  // SplitRecord keeps a record whole where its windows would be shorter than skip + 10 samples: a
  // split that short would be ignored without a word (0.15 s on 0.1-s data).
  if (g.split > 0) {
    const double ts = g.experiments[0].data.sample_time;
    const long window = std::lround(g.split / ts);
    if (window < g.skip + 10) {
      root.Table("greybox").Fail("split", FormatNumber(g.split, 6) + " s is " + std::to_string(window) +
                                              " samples of " + FormatNumber(ts, 6) + " s: a window needs at least skip + 10 = " +
                                              std::to_string(g.skip + 10));
    }
    // A window as long as every estimation record splits none of them: the key did nothing, and
    // the fit ran as one free run without a word.
    size_t longest = 0;
    for (const auto& e : g.experiments) {
      if (e.role == "estimation") longest = std::max(longest, e.data.rows());
    }
    if (window >= static_cast<long>(longest)) {
      root.Table("greybox").Fail("split", FormatNumber(g.split, 6) + " s is " + std::to_string(window) +
                                              " samples, not shorter than the longest estimation record (" +
                                              std::to_string(longest) + " samples of " + FormatNumber(ts, 6) +
                                              " s): no record would be split; give a shorter window, or 0 to fit each record whole");
    }
  }
  return g;
}

id::GreyBoxRecord RecordOf(const GreyBoxJob& g, const GreyBoxExperiment& e) {
  id::GreyBoxRecord r;
  r.name = e.name;
  r.sample_time = e.data.sample_time;
  const id::GreyBoxSignature& sig = g.laws.front().model->signature();
  auto column = [&](const std::string& quantity, const std::string& mapped) {
    const auto it = e.channels.find(quantity);
    return it != e.channels.end() ? it->second : mapped;
  };
  for (size_t i = 0; i < g.inputs.size(); ++i) {
    const std::string c = column(sig.inputs[i].name, g.inputs[i]);
    r.inputs.push_back(c.empty() ? std::vector<double>(e.data.rows(), 0.0) : e.data.Find(c).values);
  }
  for (size_t j = 0; j < g.outputs.size(); ++j) {
    r.outputs.push_back(g.outputs[j].channel.empty() ? std::vector<double>{}
                                                     : e.data.Find(column(sig.outputs[j].name, g.outputs[j].channel)).values);
  }
  for (size_t i = 0; i < g.states.size(); ++i) {
    const StateSpec& s = g.states[i];
    if (s.how == StateSpec::How::kValue) r.initial_state.push_back(s.value);
    if (s.how == StateSpec::How::kFit) r.initial_state.push_back(NAN);
    if (s.how == StateSpec::How::kData) {
      r.initial_state.push_back(r.outputs[id::GreyBoxSignature::IndexOf(sig.outputs, sig.states[i].name)][0]);
    }
  }
  return r;
}

// An estimation record cut into windows of `split` seconds, each with its own initial state
// (multiple shooting): a limit cycle's phase drifts over a long free run, which makes the
// simulation-error cost of one long window ragged; short windows keep its minimum where the
// dynamics are right. The states "data" takes come from each window's first sample.
std::vector<id::GreyBoxRecord> SplitRecord(const GreyBoxJob& g, const id::GreyBoxRecord& r) {
  const int n = r.samples();
  const int len = g.split > 0 ? static_cast<int>(std::lround(g.split / r.sample_time)) : n;
  if (len >= n || len < g.skip + 10) return {r};
  const id::GreyBoxSignature& sig = g.laws.front().model->signature();
  std::vector<id::GreyBoxRecord> out;
  for (int first = 0; first + len <= n; first += len) {
    id::GreyBoxRecord w;
    w.name = r.name + "#" + std::to_string(out.size() + 1);
    w.sample_time = r.sample_time;
    for (const auto& s : r.inputs) w.inputs.emplace_back(s.begin() + first, s.begin() + first + len);
    for (const auto& s : r.outputs) {
      w.outputs.push_back(s.empty() ? std::vector<double>{} : std::vector<double>(s.begin() + first, s.begin() + first + len));
    }
    w.initial_state = r.initial_state;
    for (size_t i = 0; i < g.states.size(); ++i) {
      if (g.states[i].how == StateSpec::How::kData) {
        w.initial_state[i] = w.outputs[id::GreyBoxSignature::IndexOf(sig.outputs, sig.states[i].name)][0];
      }
    }
    out.push_back(std::move(w));
  }
  return out;
}

}  // namespace derrick::app
