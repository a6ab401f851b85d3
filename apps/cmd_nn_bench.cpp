// `mice bench mlp`: forward, backward and Jacobian-vector-product throughput of the
// 64x64 tanh policy network on a Hopper-sized input (11 -> 3).
#include <chrono>
#include <memory>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "deep/nets/gaussian_policy.hpp"
#include "lib/error.hpp"
#include "lib/nn/mlp.hpp"

namespace mice::app {

namespace {

// Seconds taken by `iters` calls of f, after up to 10 untimed warm-up calls.
template <typename F>
double time_loop(Index iters, F&& f) {
  for (Index i = 0; i < std::min<Index>(iters, 10); ++i) f();
  const auto t0 = std::chrono::steady_clock::now();
  for (Index i = 0; i < iters; ++i) f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void add_mlp_bench(CLI::App& root, Action& action) {
  auto* bench = root.get_subcommand("bench");
  auto* cmd = bench->add_subcommand(
      "mlp",
      "forward/backward samples per second of the 64x64 tanh policy MLP (11 -> 3), one thread");
  struct Args {
    Index batch = 64;
    Index iters = 2000;
    Index obs_dim = 11;
    Index act_dim = 3;
    std::uint64_t seed = 0;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  add_integer(cmd, "--batch", a->batch, Index{1}, Index{1'000'000},
              "samples per call (default " + std::to_string(a->batch) + ")");
  add_integer(cmd, "--iters", a->iters, Index{1}, Index{1'000'000'000},
              "timed calls of each kind (default " + std::to_string(a->iters) + ")");
  add_integer(cmd, "--obs-dim", a->obs_dim, Index{1}, Index{100'000},
              "input features (Hopper: 11) (default " + std::to_string(a->obs_dim) + ")");
  add_integer(cmd, "--act-dim", a->act_dim, Index{1}, Index{100'000},
              "outputs (Hopper: 3) (default " + std::to_string(a->act_dim) + ")");
  add_integer(cmd, "--seed", a->seed, std::uint64_t{0}, ~std::uint64_t{0},
              "seed of weights and inputs (default " + std::to_string(a->seed) + ")");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      if (a->batch < 1) throw InputError("--batch", "must be >= 1");
      if (a->iters < 1) throw InputError("--iters", "must be >= 1");
      if (a->obs_dim < 1) throw InputError("--obs-dim", "must be >= 1");
      if (a->act_dim < 1) throw InputError("--act-dim", "must be >= 1");

      // The default policy (64x64 tanh, PyTorch init), random inputs and directions.
      Rng rng(a->seed);
      deep::GaussianPolicy pi(a->obs_dim, a->act_dim);
      pi.init(rng);
      const nn::Mlp& mlp = pi.mlp();
      const Vec theta = pi.params().head(mlp.num_params());
      RowMat x(a->batch, a->obs_dim), dy(a->batch, a->act_dim);
      for (Index i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
      for (Index i = 0; i < dy.size(); ++i) dy.data()[i] = normal(rng);
      Vec v(pi.num_params()), grad = Vec::Zero(mlp.num_params()), fv(pi.num_params());
      for (Index i = 0; i < v.size(); ++i) v[i] = normal(rng);
      nn::MlpWorkspace ws(mlp, a->batch);
      auto pws = pi.workspace(a->batch);

      // Time each pass; backward reuses one forward (it only reads the activations).
      const double t_fwd = time_loop(a->iters, [&] { mlp.forward(theta, x, ws); });
      mlp.forward(theta, x, ws);
      const double t_bwd = time_loop(a->iters, [&] { mlp.backward(theta, dy, ws, grad); });
      const double t_jvp =
          time_loop(a->iters, [&] { mlp.jvp(theta, v.head(mlp.num_params()), x, ws); });
      const double t_fvp = time_loop(a->iters, [&] { pi.fisher_vector_product(x, v, pws, fv); });

      // Forward flops per sample: 2 * (multiply-adds of every layer).
      double macs = 0.0;
      for (Index l = 0; l < mlp.num_layers(); ++l) {
        macs += static_cast<double>(mlp.fan_in(l) * mlp.fan_out(l));
      }
      const double samples = static_cast<double>(a->batch * a->iters);
      Report r;
      r.add("benchmark", std::string("mlp"))
          .add("network",
               std::to_string(a->obs_dim) + "-64-64-" + std::to_string(a->act_dim) + " tanh")
          .add("params", mlp.num_params())
          .add("batch", a->batch)
          .add("iters", a->iters)
          .add("threads", 1)
          .add("forward_samples_per_s", samples / t_fwd)
          .add("backward_samples_per_s", samples / t_bwd)
          .add("jvp_samples_per_s", samples / t_jvp)
          .add("fvp_samples_per_s", samples / t_fvp)
          .add("forward_gflops", 2.0 * macs * samples / t_fwd * 1e-9)
          .add("seconds_total", t_fwd + t_bwd + t_jvp + t_fvp);
      r.print(a->json);
      return 0;
    };
  });
}

}  // namespace

MICE_COMMAND(93, add_mlp_bench);

}  // namespace mice::app
