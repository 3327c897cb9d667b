"""The smooth fit of the reproduction's map (adh_map_gp through reanalysis.gp_fit) on made-up runs whose
answer is known: a surface of two coordinates with seed noise of a known size, twice per spec.
- Noise alone: τ = 0 is not rejected, and the leave-one-out RMS is the seed scatter within 25 % (the
  surface's own uncertainty adds to it, and 120 specs leave the pooled seed sd 6 % uncertain).
- A hidden third influence that the two coordinates do not carry (an offset of 2 × the seed sd per spec,
  shared by its two seeds): τ is significant and within a factor 2 of the offset's size.
- A hidden offset per group (each group here has its own a0/R, so the surface can bend to it): the
  group-out error is at least 1.5 × the leave-one-out one, which is what the group-out column is for.
Run: python3 map_gp_test.py PATH/TO/adh_map_gp"""
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reanalysis  # noqa: E402

SEED_SD = 0.03


def runs(rng, spec_offset_sd=0.0, group_offset_sd=0.0):
    out = []
    for g in range(12):
        a0r = math.exp(-3.0 + 2.0 * g / 11)
        group_offset = rng.gauss(0.0, group_offset_sd)
        for k in range(10):
            ad = math.exp(4.5 * k / 9)
            offset = group_offset + rng.gauss(0.0, spec_offset_sd)
            surface = 2.0 + 0.4 * math.tanh(math.log(ad) - 2.0) - 0.3 * math.log(a0r)
            for seed in (1, 2):
                out.append({"r": float(g), "w": 30.0, "E": 1e9, "ad": ad, "ad_eff": ad, "a0R": a0r, "seed": seed,
                            "z": surface + offset + rng.gauss(0.0, SEED_SD), "preset": "standard", "phi_in": 0.01,
                            "box": 20, "n": 1000, "mu": 0.3, "gravity": True})
    return out


def main():
    tool = sys.argv[1]
    coords = dict(reanalysis.GP_COORDINATES)["ln Ad, ln a0/R"]
    rng = random.Random(20261225)
    failures = []
    noise = reanalysis.gp_fit(tool, runs(rng), "z", coords)
    ratio = noise["loo_rms"] / noise["seed_sd"]
    print(f"noise alone: LOO/seed {ratio:.3f}, tau {noise['extra_noise_sd']:.4f}, LR {noise['likelihood_ratio_tau']:.2f}")
    if not noise["within_seed_scatter"]:
        failures.append("noise alone: tau = 0 rejected")
    if not 0.9 <= ratio <= 1.25:
        failures.append(f"noise alone: LOO/seed {ratio:.3f} outside [0.9, 1.25]")
    hidden = reanalysis.gp_fit(tool, runs(rng, spec_offset_sd=2.0 * SEED_SD), "z", coords)
    tau = hidden["extra_noise_sd"]
    print(f"hidden offset {2 * SEED_SD}: tau {tau:.4f}, LR {hidden['likelihood_ratio_tau']:.2f}, "
          f"LOO {hidden['loo_rms']:.4f}, group out {hidden['logo']['rms']:.4f}")
    if hidden["within_seed_scatter"]:
        failures.append("hidden offset: tau = 0 not rejected")
    if not SEED_SD <= tau <= 4.0 * SEED_SD:
        failures.append(f"hidden offset: tau {tau:.4f} not within a factor 2 of {2 * SEED_SD}")
    grouped = reanalysis.gp_fit(tool, runs(rng, group_offset_sd=2.0 * SEED_SD), "z", coords)
    print(f"hidden group offset {2 * SEED_SD}: LOO {grouped['loo_rms']:.4f}, group out {grouped['logo']['rms']:.4f}")
    if not grouped["logo"]["rms"] >= 1.5 * grouped["loo_rms"]:
        failures.append("hidden group offset: the group-out error is not 1.5x the leave-one-out one")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
