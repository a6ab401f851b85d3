// Tests of reward and cost normalization in deep/train/trainer.cpp (OmniSafe's
// RewardNormalize and CostNormalize, docs/parity.md 1.2): each step's values of every
// environment are pushed into a running scalar normalizer, then standardized with the
// updated statistics (raw while at most one sample was seen), clipped to +-5. Checked
// against a direct recomputation from all raw values seen so far.
// Source: deep/train/trainer.cpp, deep/nets/normalizer.cpp, deep/train/preset.cpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "deep/train/preset.hpp"
#include "deep/train/trainer.hpp"
#include "lib/error.hpp"

using namespace mice;
using namespace mice::deep;

namespace {

TrainConfig small(const std::string& algo) {
  TrainConfig c = TrainConfig::for_algorithm(algo);
  c.num_envs = 3;
  c.steps_per_epoch = 600;
  c.total_steps = 1200;
  c.cpo.critic_iters = 1;
  c.ppo.update_iters = 1;
  c.seed = 4;
  c.eval_episodes = 0;
  return c;
}

// OmniSafe's law recomputed directly: after the values of steps 0..t (every environment)
// are seen, value v of step t becomes clip((v - mean) / max(std, 1e-2), -5, 5), with the
// unbiased std of everything seen; unchanged while one value or none was seen.
Vec direct_normalized(const Vec& raw, Index envs, Index steps) {
  Vec out(raw.size());
  std::vector<double> seen;
  for (Index t = 0; t < steps; ++t) {
    for (Index e = 0; e < envs; ++e) seen.push_back(raw[e * steps + t]);
    const double n = static_cast<double>(seen.size());
    double mean = 0.0, ss = 0.0;
    for (double v : seen) mean += v / n;
    for (double v : seen) ss += (v - mean) * (v - mean);
    const double std = std::max(std::sqrt(ss / (n - 1.0)), 1e-2);
    for (Index e = 0; e < envs; ++e) {
      const double v = raw[e * steps + t];
      out[e * steps + t] = seen.size() <= 1 ? v : std::clamp((v - mean) / std, -5.0, 5.0);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("reward and cost normalization follow OmniSafe's law, episode sums stay raw",
          "[normalize]") {
  for (const char* algo : {"cpo", "mice-pidlag"}) {
    INFO(algo);
    TrainConfig off = small(algo), on = small(algo);
    on.reward_normalize = true;
    on.cost_normalize = true;
    Trainer a(off), b(on);
    LogRow ra, rb;
    // The first epoch's actions do not depend on rewards or costs: the same trajectories.
    a.run_epoch(ra);
    b.run_epoch(rb);
    const RolloutBuffer& raw = a.buffer();
    const RolloutBuffer& norm = b.buffer();
    const Index envs = raw.num_envs(), steps = raw.steps_per_env();
    REQUIRE(norm.raw_costs() == raw.costs());
    REQUIRE(raw.raw_costs() == raw.costs());
    const Vec want_r = direct_normalized(raw.rewards(), envs, steps);
    const Vec want_c = direct_normalized(raw.costs(), envs, steps);
    for (Index i = 0; i < raw.size(); ++i) {
      REQUIRE(norm.rewards()[i] == Approx(want_r[i]).margin(1e-12));
      REQUIRE(norm.costs()[i] == Approx(want_c[i]).margin(1e-12));
    }
    REQUIRE(norm.rewards() != raw.rewards());
    REQUIRE(b.reward_normalizer().count() == envs * steps);
    REQUIRE(b.cost_normalizer().count() == envs * steps);
    REQUIRE(a.reward_normalizer().count() == 0);
    // The window of episode sums (OmniSafe's Metrics/EpRet, EpCost) is in raw units.
    REQUIRE(rb.get("Metrics/Episodes") == ra.get("Metrics/Episodes"));
    REQUIRE(rb.get("Metrics/Episodes") > 0);
    REQUIRE(rb.get("Metrics/EpRet") == ra.get("Metrics/EpRet"));
    REQUIRE(rb.get("Metrics/EpCost") == ra.get("Metrics/EpCost"));
  }
}

TEST_CASE("normalizers are in the checkpoint: a restored trainer continues bit for bit",
          "[normalize]") {
  TrainConfig c = small("cpo");
  c.reward_normalize = true;
  c.cost_normalize = true;
  Trainer whole(c), first(c);
  LogRow row;
  whole.run_epoch(row);
  first.run_epoch(row);
  const Json ckpt = first.checkpoint();
  REQUIRE(ckpt.contains("reward_normalizer"));
  REQUIRE(ckpt.contains("cost_normalizer"));
  Trainer resumed(c);
  resumed.restore(ckpt, "ckpt");
  LogRow w, r;
  whole.run_epoch(w);
  resumed.run_epoch(r);
  REQUIRE(resumed.buffer().rewards() == whole.buffer().rewards());
  REQUIRE(resumed.checkpoint().dump() == whole.checkpoint().dump());
  // A checkpoint without the normalizer its configuration needs is refused by name.
  Json missing = ckpt;
  missing.erase("cost_normalizer");
  Trainer other(c);
  CHECK_THROWS_WITH(other.restore(missing, "ckpt"), Catch::Contains("cost_normalizer"));
  // Off, the checkpoint has no normalizer fields (outputs as before the keys existed).
  Trainer plain(small("cpo"));
  plain.run_epoch(row);
  REQUIRE(!plain.checkpoint().contains("reward_normalizer"));
}

TEST_CASE("presets: each parses, names a source per key, and applies as documented", "[preset]") {
  REQUIRE(preset_list() ==
          "omnisafe-cpo, omnisafe-cppopid, omnisafe-ppolag, omnisafe-trpolag, omnisafe-cup, "
          "omnisafe-pposaute, omnisafe-trposaute, omnisafe-pposimmerpid, omnisafe-trposimmerpid, "
          "mice-authors, mice-paper");
  for (const Preset& p : presets()) {
    INFO(p.name);
    REQUIRE(!p.keys.empty());
    for (const PresetKey& k : p.keys) REQUIRE(k.source.size() > 10);
  }
  // The OmniSafe presets are today's defaults of their algorithms, key for key.
  for (const char* algo : {"cpo", "mice-cpo"}) {
    TrainConfig c = TrainConfig::for_algorithm(algo);
    const std::vector<std::string> set = apply_preset(c, find_preset("omnisafe-cpo"));
    REQUIRE(set.size() == find_preset("omnisafe-cpo").keys.size());
    REQUIRE(params_to_json(c) == params_to_json(TrainConfig::for_algorithm(algo)));
    REQUIRE(c.preset == "omnisafe-cpo");
  }
  for (const char* algo : {"pidlag", "mice-pidlag"}) {
    TrainConfig c = TrainConfig::for_algorithm(algo);
    apply_preset(c, find_preset("omnisafe-cppopid"));
    REQUIRE(params_to_json(c) == params_to_json(TrainConfig::for_algorithm(algo)));
    TrainConfig wrong = TrainConfig::for_algorithm(algo);
    CHECK_THROWS_WITH(apply_preset(wrong, find_preset("omnisafe-cpo")),
                      Catch::Contains("is for cpo, mice-cpo"));
  }
  // PPOLag.yaml, TRPOLag.yaml, CUP.yaml and the Saute and Simmer files are the defaults of
  // their algorithms, key for key.
  for (const auto& [algo, preset] : {std::pair{"ppo-lag", "omnisafe-ppolag"},
                                     {"mice-ppo-lag", "omnisafe-ppolag"},
                                     {"trpo-lag", "omnisafe-trpolag"},
                                     {"mice-trpo-lag", "omnisafe-trpolag"},
                                     {"cup", "omnisafe-cup"},
                                     {"mice-cup", "omnisafe-cup"},
                                     {"ppo-saute", "omnisafe-pposaute"},
                                     {"trpo-saute", "omnisafe-trposaute"},
                                     {"ppo-simmerpid", "omnisafe-pposimmerpid"},
                                     {"trpo-simmerpid", "omnisafe-trposimmerpid"}}) {
    INFO(algo);
    TrainConfig c = TrainConfig::for_algorithm(algo);
    apply_preset(c, find_preset(preset));
    REQUIRE(params_to_json(c) == params_to_json(TrainConfig::for_algorithm(algo)));
  }
  // mice-authors: MICE.yaml's setting; the MICE keys only for a MICE algorithm.
  TrainConfig m = TrainConfig::for_algorithm("mice-cpo");
  apply_preset(m, find_preset("mice-authors"));
  CHECK(m.num_envs == 10);
  CHECK(m.reward_normalize);
  CHECK(m.cost_normalize);
  CHECK(m.cpo.critic_batch == 128);
  CHECK(m.critic_lr == 1e-3);
  CHECK(m.mice.model.variant == cost::Variant::Release);
  CHECK(m.mice.model.release_factor == 5.0);
  CHECK(m.mice.model.release_buffer == 100);
  CHECK(m.mice.model.release_k == 10);
  CHECK(m.mice.model.release_dim == 8);
  TrainConfig pid = TrainConfig::for_algorithm("pidlag");
  const std::vector<std::string> set = apply_preset(pid, find_preset("mice-authors"));
  CHECK(pid.num_envs == 10);
  CHECK(pid.critic_lr == 1e-3);
  CHECK(pid.ppo.batch_size == 128);
  CHECK(pid.ppo.update_iters == 40);  // CPPOPID's, not CPO's 10
  CHECK(std::none_of(set.begin(), set.end(), [](const std::string& k) { return k[0] == 'm'; }));
  // mice-paper: table 1; the trust-region bound only for the CPO family.
  TrainConfig pp = TrainConfig::for_algorithm("mice-pidlag");
  apply_preset(pp, find_preset("mice-paper"));
  CHECK(pp.ppo.target_kl == 0.02);
  CHECK(pp.critic_lr == 3e-4);
  CHECK(pp.ppo.batch_size == 64);
  CHECK(pp.mice.model.h == 0.6);
  CHECK(pp.mice.model.variant == cost::Variant::Paper);
  CHECK_THROWS_WITH(find_preset("nope"), Catch::Contains("unknown preset 'nope'"));
}

TEST_CASE("preset documents: bad ones are refused naming the field", "[preset]") {
  const Json good = Json::parse(R"({"name": "x", "about": "y",
      "keys": [{"key": "num_envs", "value": 2, "source": "somewhere:1"}]})");
  CHECK(parse_preset(good, "p").keys.size() == 1);
  auto bad = [&](const char* text, const char* message) {
    INFO(text);
    CHECK_THROWS_WITH(parse_preset(Json::parse(text), "p"), Catch::Contains(message));
  };
  bad(R"({"name": "x", "about": "y", "keys": [{"key": "nope", "value": 1, "source": "s:1"}]})",
      "p.keys[0].key");
  bad(R"({"name": "x", "about": "y", "keys": [{"key": "num_envs", "value": 1, "source": "s:1"},
      {"key": "num_envs", "value": 2, "source": "s:2"}]})",
      "given twice");
  bad(R"({"name": "x", "about": "y", "keys": [{"key": "num_envs", "value": "ten", "source": "s:1"}]})",
      "p.keys[0].value");
  bad(R"({"name": "x", "about": "y", "keys": [{"key": "num_envs", "value": 1, "source": ""}]})",
      "p.keys[0].source");
  bad(R"({"name": "x", "about": "y", "extra": 1, "keys": []})", "p.extra");
  bad(R"({"name": "x", "about": "y", "keys": [{"key": "clip", "value": 0.1, "source": "s:1",
      "algos": ["cpo"]}]})",
      "has no key clip");
}
