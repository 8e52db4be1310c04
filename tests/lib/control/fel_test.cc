// Thesis 5.1.4: the feedback-error-learning controller, its MLP and the update rule (5.38)–(5.40).

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/control/feedback_error_learning.h"
#include "derrick/control/mlp.h"
#include "support/jet_check.h"

namespace derrick::control {
namespace {

TEST_CASE("MLP: seeded initialisation is deterministic and small", "[control][fel]") {
  MlpOptions o;  // the thesis's network: 2 inputs, 8 sigmoid neurons, linear output
  const Mlp<double> a(o), b(o);
  CHECK(a.num_parameters() == 8 * (2 + 2) + 1);
  CHECK(a.parameters() == b.parameters());
  CHECK(a.parameters().cwiseAbs().maxCoeff() <= o.init_range);
  o.seed = 2;
  const Mlp<double> c(o);
  CHECK(c.parameters() != a.parameters());
  MlpOptions bad;
  bad.inputs = 0;
  CHECK_THROWS_AS(Mlp<double>(bad), InputError);
}

TEST_CASE("MLP: forward pass is sigmoid hidden layer plus linear output", "[control][fel]") {
  MlpOptions o;
  o.inputs = 1;
  o.hidden = 2;
  o.output_scale = 10.0;
  o.input_scale = {2.0};
  Mlp<double> m(o);
  VectorX<double> x(m.num_parameters());
  // Neuron j: [w1j, b1j]; then [w21, w22], then b2.
  x << 0.5, -0.1, -1.0, 0.2, 0.3, -0.7, 0.05;
  m.set_parameters(x);
  const double in = 1.4, xn = in / 2.0;
  auto sig = [](double z) { return 1.0 / (1.0 + std::exp(-z)); };
  const double expected = 10.0 * (0.3 * sig(0.5 * xn - 0.1) - 0.7 * sig(-1.0 * xn + 0.2) + 0.05);
  CHECK(m.Evaluate({in}) == Approx(expected).epsilon(1e-15));
  CHECK(m.Output(std::vector<double>{in}) == Approx(expected).epsilon(1e-15));
  // Saturated neurons stay finite (the sigmoid is evaluated in its overflow-free form).
  CHECK(std::isfinite(m.Evaluate({1e6})));
}

TEST_CASE("(5.38)-(5.40): the update with learning rate eta and momentum alpha", "[control][fel]") {
  MlpOptions o;
  o.learning_rate = 0.5;  // the thesis's values
  o.momentum = 1e-4;
  o.output_scale = 4.0;
  Mlp<double> m(o);
  const double e1 = 0.8, e2 = -0.3;
  const VectorX<double> x0 = m.parameters();
  m.Evaluate({0.2, 1.0});
  const VectorX<double> j1 = m.jacobian();
  m.Train(e1);
  // First step: D(0) = 0, so Z = 0 and X1 = X0 + η·J·e (e normalised by the output scale).
  const VectorX<double> step1 = 0.5 * j1 * (e1 / 4.0);
  CHECK((m.parameters() - (x0 + step1)).cwiseAbs().maxCoeff() < 1e-15);
  const VectorX<double> x1 = m.parameters();
  m.Evaluate({0.1, 1.1});
  const VectorX<double> j2 = m.jacobian();
  m.Train(e2);
  // Second step: D(1) = α·0 − η·J1·e1 (5.39), Z(1) = α·D(1) (5.40), X2 = X1 + η·J2·e2 + Z(1) (5.38).
  const VectorX<double> d1 = -step1;
  CHECK((m.parameters() - (x1 + 0.5 * j2 * (e2 / 4.0) + 1e-4 * d1)).cwiseAbs().maxCoeff() < 1e-15);

  SECTION("classical momentum flips the sign of Z") {
    o.classical_momentum = true;
    Mlp<double> c(o);
    c.Evaluate({0.2, 1.0});
    c.Train(e1);
    c.Evaluate({0.1, 1.1});
    c.Train(e2);
    CHECK((c.parameters() - (x1 + 0.5 * j2 * (e2 / 4.0) - 1e-4 * d1)).cwiseAbs().maxCoeff() < 1e-15);
  }
  SECTION("the gradient step moves the output toward the learning signal") {
    MlpOptions go;
    go.learning_rate = 0.1;
    go.momentum = 0.0;
    Mlp<double> g(go);
    const double before = g.Evaluate({0.5, 1.0});
    g.Train(1.0);
    const double after = g.Output(std::vector<double>{0.5, 1.0});
    // First order: Δys = η·|dys/dX|²·e > 0.
    CHECK(after - before == Approx(0.1 * g.jacobian().squaredNorm()).epsilon(1e-2));
  }
}

// Initial weights of ±1, so that the derivatives are not those of a nearly linear network.
MlpOptions WideInit() {
  MlpOptions o;
  o.init_range = 1.0;
  o.seed = 3;
  return o;
}

TEST_CASE("MLP forward pass and one training step with Jet agree with central differences", "[control][fel][jet]") {
  auto forward = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    Mlp<S> m(WideInit());
    return std::vector<S>{m.Evaluate({in[0], in[1]})};
  };
  testing::CheckJetAgainstCentralDifferences<2>(forward, {0.3, 1.2});
  auto trained = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    Mlp<S> m(WideInit());
    m.Evaluate({in[0], in[1]});
    m.Train(in[2]);
    return std::vector<S>{m.Evaluate({in[0], in[1]})};
  };
  testing::CheckJetAgainstCentralDifferences<3>(trained, {0.3, 1.2, 0.7});
}

// A proportional base controller: FEL needs only the LoopController interface.
template <typename T>
struct PController {
  T kp;
  T Update(const LoopInput<T>& in) { return kp * (in.reference - in.measurement); }
  void Reset() {}
};

struct FelRun {
  std::vector<double> u, u_fb, u_nn, error;
};
// First-order plant τ·ẏ = −y + (u − d) with a constant load d, discretised exactly at h = 1 ms;
// reference r = 1 + 0.5·sin(2πt/4). The inverse model the network should learn is
// u* = r + τ·ṙ + d: its r + d part from the r input, the rest from e.
FelRun RunFel(std::uint32_t seed, bool learn, double seconds) {
  MlpOptions mo;
  mo.learning_rate = 0.01;  // per 1 ms sample (see below)
  mo.seed = seed;
  FelOptions fo;
  fo.learn = learn;
  FeedbackErrorLearning<PController<double>, double> fel(PController<double>{2.0}, mo, fo);
  const double h = 1e-3, tau = 0.5, d = 0.5, a = std::exp(-h / tau);
  double y = 0.0;
  FelRun run;
  const int n = static_cast<int>(seconds / h);
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    const double r = 1.0 + 0.5 * std::sin(2 * M_PI * t / 4.0);
    const double u = fel.Update(LoopInput<double>{r, y, 0.0, 0.0});
    run.u.push_back(u);
    run.u_fb.push_back(fel.feedback());
    run.u_nn.push_back(fel.learned());
    run.error.push_back(r - y);
    y = a * y + (1.0 - a) * (u - d);
  }
  return run;
}

double Rms(const std::vector<double>& v, size_t from, size_t to) {
  double s = 0.0;
  for (size_t i = from; i < to; ++i) s += v[i] * v[i];
  return std::sqrt(s / static_cast<double>(to - from));
}

TEST_CASE("FEL: the MLP learns to replace the feedback output on a first-order plant", "[control][fel]") {
  // η = 0.01 per 1 ms sample is 10/s of adaptation; the thesis's η = 0.5 per 1e-5 s would be
  // 5e4/s, which at this sample time would be a per-sample step of 50 and diverge.
  const FelRun fel = RunFel(7, true, 20.0);
  const FelRun p_only = RunFel(7, false, 20.0);
  const size_t n = fel.u.size(), last = n - 4000;  // the last reference period, 16–20 s
  auto share = [&](size_t from, size_t to) { return Rms(fel.u_fb, from, to) / Rms(fel.u, from, to); };
  const double share_10ms = share(0, 10), share_1s = share(0, 1000), share_end = share(last, n);
  INFO("feedback share of the command: " << share_10ms << " in the first 10 ms, " << share_1s
       << " in the first second, " << share_end << " at 16-20 s");
  // Measured: 0.86, 0.21, 0.016. The network starts at ±0.1 against u_fb = 2 and integrates u_fb at
  // η·|dys/dX|² ≈ 0.03 per sample, so it takes over within about 50 ms, with some overshoot in the
  // first second. Bounds: a share above 0.8 at the start, below 0.05 at the end (a 16× shrink).
  CHECK(share_10ms > 0.8);
  CHECK(share_1s < share_10ms);
  CHECK(share_end < 0.05);
  CHECK(share_end < share_1s);
  // The network now carries the load: its mean over a period is mean(u*) = mean(r) + d = 1.5.
  double mean_nn = 0.0;
  for (size_t i = last; i < n; ++i) mean_nn += fel.u_nn[i];
  mean_nn /= static_cast<double>(n - last);
  CHECK(mean_nn == Approx(1.5).epsilon(0.05));
  // And tracking is better than the proportional loop alone, whose steady error is (r + d)/(1 + kp)
  // ≈ 0.5: FEL's RMS error over the last period is 0.012 (bound 0.05), P alone 0.51.
  const double rms_fel = Rms(fel.error, last, n), rms_p = Rms(p_only.error, last, n);
  INFO("RMS error: FEL " << rms_fel << ", P alone " << rms_p);
  CHECK(rms_fel < 0.05);
  CHECK(rms_p > 0.4);
}

TEST_CASE("FEL: runs are deterministic for a seed", "[control][fel]") {
  const FelRun a = RunFel(11, true, 2.0), b = RunFel(11, true, 2.0), c = RunFel(12, true, 2.0);
  CHECK(a.u == b.u);  // bit for bit
  CHECK(a.u != c.u);
  // Another seed learns too: the feedback share at 1.5–2 s is small either way.
  CHECK(Rms(c.u_fb, 1500, 2000) / Rms(c.u, 1500, 2000) < 0.1);
}

TEST_CASE("FEL: the sum is clamped and learning stops while saturated", "[control][fel]") {
  FelOptions fo;
  fo.u_max = 1.0;
  FeedbackErrorLearning<PController<double>, double> fel(PController<double>{100.0}, MlpOptions{}, fo);
  const VectorX<double> x0 = fel.network().parameters();
  // u_fb = 100 pushes the sum past u_max: the network must not wind up.
  for (int k = 0; k < 10; ++k) CHECK(fel.Update(LoopInput<double>{1.0, 0.0, 0.0, 0.0}) == 1.0);
  CHECK(fel.network().parameters() == x0);
  fel.Reset();
  CHECK(fel.network().parameters() == x0);
}

}  // namespace
}  // namespace derrick::control
