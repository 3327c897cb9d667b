#!/usr/bin/env python3
"""The reproduction report's verdict rules (tests/bench/reproduction/report.py) on made-up runs whose
answer is known: each rule must pass the runs that follow the paper and fail those that do not, and the
plain summary must file each verdict under the list its words put it in. No campaign data is read."""
import math
import os
import sys
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, "tests", "bench", "reproduction"))
import campaign  # noqa: E402
import reanalysis  # noqa: E402
import reanalysis_figures  # noqa: E402
import report  # noqa: E402

ADS = (1.0, 3.0, 10.0, 30.0, 96.0)


def run(r, w, ad, phi, u_vc, seed=1):
    """One settled run as report.row() gives it, with only what the rules read."""
    return {"r": r, "w": w, "E": 1e10, "ad": ad, "phi": phi, "z": 3.0, "u_vc": u_vc, "seed": seed,
            "settled": True, "valid": True}


def group(r, w, slope_low, slope_high, u_vc_at_96):
    """phi(log10 Ad) with one slope per decade up to Ad 20 and another above it, continuous at Ad 20."""
    out = []
    for ad in ADS:
        x = math.log10(ad)
        phi = 0.55 + slope_low * min(x, math.log10(20)) + slope_high * max(0.0, x - math.log10(20))
        out.append(run(r, w, ad, phi, u_vc_at_96 * math.sqrt(96 / ad)))
    return out


class AdhesiveRegimes(unittest.TestCase):
    def test_every_group_flatter_above_ad_20_is_met(self):
        runs = group(1, 30, -0.17, -0.11, 2.5) + group(1, 15, -0.15, -0.12, 3.2)
        _, verdict, evidence = report.adhesive_regimes_check(runs)
        self.assertEqual(verdict, "met")
        # each side's samples lie on one line, so the fit returns the made-up slopes to the digits printed
        self.assertIn("1 µm, w 30: -0.170 per decade of Ad at 1–20, -0.110 above 20 (U0/v_c 2.5 at Ad 96)", evidence)

    def test_a_group_that_steepens_above_ad_20_fails_it_and_is_named_by_u0_over_vc(self):
        runs = group(1, 30, -0.17, -0.11, 2.5) + group(10, 5, -0.065, -0.22, 9.9)
        _, verdict, evidence = report.adhesive_regimes_check(runs)
        self.assertEqual(verdict, "not met: flatter above Ad 20 in 1 of 2 (r_p, w) (1 µm w 30)")
        self.assertIn("land at U0/v_c 2.5 or less at their highest Ad, the others at 9.9 or more: "
                      "U0/v_c separates them", evidence)

    def test_one_ad_above_20_is_not_enough(self):
        runs = [x for x in group(1, 30, -0.17, -0.11, 2.5) if x["ad"] != 30.0]
        _, verdict, _ = report.adhesive_regimes_check(runs)
        self.assertEqual(verdict, "not established")


class Phi96Causes(unittest.TestCase):
    def test_names_the_group_nearest_the_paper_and_adds_the_fidelity_bias_to_it(self):
        groups = {(1.0, 30.0): [0.18, 0.19], (10.0, 5.0): [0.34]}
        text = report.phi96_causes_text(groups, [], {"phi": 0.001})
        self.assertIn("Nearest the paper: 1 µm, w 30, +0.031 from 0.154", text)
        self.assertIn("moves φ by +0.001, which puts that group at 0.186, still outside the paper's band", text)
        text = report.phi96_causes_text(groups, [], {"phi": -0.02})
        self.assertIn("puts that group at 0.165, inside the paper's band", text)


class StructureStopProbe(unittest.TestCase):
    def test_still_means_within_the_rules_own_window_bounds(self):
        rule = {"phi_change_bound": 0.002, "contact_change_per_sphere_bound": 0.001}
        before = {"phi": 0.5794, "z_mean": 3.945}
        self.assertTrue(report.still_by_the_rule(dict(phi=0.5793, z_mean=3.945, structure=rule), before))
        self.assertFalse(report.still_by_the_rule(dict(phi=0.5830, z_mean=3.945, structure=rule), before))
        self.assertFalse(report.still_by_the_rule(dict(phi=0.5794, z_mean=3.950, structure=rule), before))

    def test_softer_spheres_at_ad_96_are_weighed_against_the_papers_band(self):
        soft = [dict(run(5, 30, 96.0, 0.175, 0.93), E=1e8), dict(run(5, 30, 96.0, 0.19, 2.0), E=1e9),
                dict(run(5, 30, 10.0, 0.30, 2.9), E=1e8)]
        text = report.phi96_causes_text({(1.0, 30.0): [0.186]}, [], {}, soft)
        self.assertIn("softer spheres: 5 µm, w 30, E 1e+08: 0.175 (inside the paper's band), "
                      "5 µm, w 30, E 1e+09: 0.190 (outside the paper's band)", text)


class LowAdBox(unittest.TestCase):
    def low(self, phi, z):
        return dict(run(5, 30, 0.1, phi, 30.0), z=z, phi_bound=0.02, z_bound=0.25)

    def test_inside_is_met_just_outside_is_met_within_the_bound_and_far_outside_is_not(self):
        inside = [self.low(0.60, 4.1), self.low(0.56, 4.3)]
        self.assertEqual(report.low_ad_box_check(inside)[0], "met")
        verdict, evidence = report.low_ad_box_check(inside + [self.low(0.61, 3.998)])
        self.assertEqual(verdict, "met within the runs' fidelity bounds (1 of 3 outside the box by less than their bound)")
        self.assertIn("outside: Ad 0.1/5 µm/w 30 seed 1: φ 0.610, Z 3.998 (bounds ±0.02, ±0.25)", evidence)
        self.assertEqual(report.low_ad_box_check(inside + [self.low(0.61, 3.70)])[0], "not met")
        self.assertEqual(report.low_ad_box_check(inside + [self.low(0.67, 4.1)])[0], "not met")


class Summary(unittest.TestCase):
    def test_each_verdict_goes_to_the_list_its_words_say(self):
        checks = [("A", "met", ""), ("B", "not met", ""), ("C", "provisional (one run): met", ""),
                  ("D", "met (RLP only; RCP not tested)", ""), ("E", "measured: x", ""),
                  ("F", "consistent: y", ""), ("G", "not established", ""), ("H", "inconsistent: z", "")]
        text = report.summary_text(checks)
        lines = {line.split(":")[0]: line for line in text.splitlines() if line.startswith("- ")}
        self.assertEqual(lines["- Matches the paper"], "- Matches the paper: A (met); F (consistent: y).")
        self.assertEqual(lines["- Does not match"], "- Does not match: B (not met); H (inconsistent: z).")
        self.assertEqual(lines["- Not settled yet"], "- Not settled yet: C (provisional (one run): met); "
                                                    "D (met (RLP only; RCP not tested)); G (not established).")
        self.assertEqual(lines["- Measured beside the paper"], "- Measured beside the paper: E (measured: x).")


class RegimeOfTheCompanionStudy(unittest.TestCase):
    @staticmethod
    def bed(phi, ad=0.1, bound=0.02):
        return {"ad": ad, "r": 50, "w": 5, "seed": 1, "phi": phi, "phi_bound": bound}

    def test_inside_is_met_just_outside_is_met_within_the_bound_and_far_outside_is_not(self):
        rlp = (0.53, 0.62)
        self.assertEqual(report.regime_phi_check([self.bed(0.60), self.bed(0.55)], *rlp)[0], "met")
        verdict, evidence = report.regime_phi_check([self.bed(0.60), self.bed(0.624)], *rlp)
        self.assertEqual(verdict, "met within the runs' fidelity bounds")
        self.assertIn("2 runs, φ 0.600–0.624; outside: Ad 0.1/50 µm/w 5 seed 1: φ 0.624 (bound ±0.02)", evidence)
        self.assertEqual(report.regime_phi_check([self.bed(0.60), self.bed(0.62)], *rlp)[0],
                         "met within the runs' fidelity bounds")  # the upper end belongs to the next regime
        self.assertEqual(report.regime_phi_check([self.bed(0.579, ad=0.003)], 0.62, 1.0)[0], "not met")  # 0.041 below
        self.assertEqual(report.regime_phi_check([self.bed(0.624, bound=None)], *rlp)[0], "not met")  # no bound stated


class Continuation(unittest.TestCase):
    """A run that met the default simulated-time cap unsettled is run on with a longer cap, and the
    report shows the continuation in its place; nothing else is continued."""

    @staticmethod
    def record(ad, settled, cap_s=None):
        spec = {"seed": 1, "particles": {"radius_um": 50.0}, "deposition": {"adhesion_number": ad}}
        if cap_s:
            spec["deposition"]["max_sim_time_s"] = cap_s
        return {"key": campaign.key_of(spec), "spec": spec, "result": {"settled": settled, "sim_time_cap_s": 0.335}}

    def setUp(self):
        self.saved = campaign.records, report.row
        self.capped, self.at_rest, self.capped_by_hand = self.record(0.3, False), self.record(1.0, True), self.record(3.0, False, 0.1)
        campaign.records = lambda name: [self.capped, self.at_rest, self.capped_by_hand]
        report.row = lambda rec: {"key": rec["key"], "settled": rec["result"]["settled"]}

    def tearDown(self):
        campaign.records, report.row = self.saved

    def test_only_a_run_capped_by_the_default_is_continued_at_four_times_its_cap(self):
        (spec,) = campaign.continued_specs("campaign")
        self.assertAlmostEqual(spec["deposition"]["max_sim_time_s"], 4 * 0.335, places=4)
        self.assertEqual(campaign.original_key(spec), self.capped["key"])
        self.assertNotIn("max_sim_time_s", self.capped["spec"]["deposition"])  # the record itself is untouched

    def test_the_continuation_takes_the_capped_runs_place_and_the_others_stay(self):
        (spec,) = campaign.continued_specs("campaign")
        more = {"key": campaign.key_of(spec), "spec": spec, "result": {"settled": True}}
        rows = [report.row(r) for r in (self.capped, self.at_rest, self.capped_by_hand)]
        shown, continued = report.with_continuations(rows, [more])
        self.assertEqual([x["key"] for x in shown], [more["key"], self.at_rest["key"], self.capped_by_hand["key"]])
        self.assertEqual([x["settled"] for x in shown], [True, True, False])
        self.assertEqual(len(continued), 1)


class ShortVerdict(unittest.TestCase):
    def test_a_table_cell_keeps_the_verdicts_first_words(self):
        self.assertEqual(report.short_verdict("not met: flatter above Ad 20 in 2 of 12 (r_p, w)"), "not met")
        self.assertEqual(report.short_verdict("met within the runs' fidelity bounds (2 of 48 outside)"),
                         "met within the runs' fidelity bounds")
        self.assertEqual(report.short_verdict("provisional (one run): met"), "provisional (one run)")
        self.assertEqual(report.short_verdict("not met on all runs, met below Z 3.8"), "not met on all runs, met below Z 3.8")

    def test_the_envelope_column_marks_a_changed_verdict_and_names_only_those(self):
        full = [report.claim("a", "paper", "A", "1", "0.2", "not met", "e"), report.claim("b", "paper", "B", "1", "0.9", "met", "e")]
        inside = [report.claim("a", "paper", "A", "1", "0.1", "met", "e"), report.claim("b", "paper", "B", "1", "0.9", "met", "e")]
        self.assertEqual(report.envelope_cell(full[0], inside[0]), "**met** (0.1)")
        self.assertEqual(report.envelope_cell(full[1], inside[1]), "same")
        self.assertEqual([c["id"] for c, _ in report.changed(full, inside)], ["a"])


class GravityEnvelope(unittest.TestCase):
    def test_the_highest_ad_inside_is_where_the_engines_formula_reaches_3_percent(self):
        for r, w in ((1.0, 30.0), (5.0, 15.0), (50.0, 5.0)):
            lim = reanalysis.ad_limit(r, w)
            effect = campaign.gravity_effect(campaign.u0_of(lim, r, w), r)
            self.assertAlmostEqual(effect, 0.03, places=9)
        self.assertEqual(reanalysis.envelope_table([{"r": 5.0, "w": 5.0}])[0][3], [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0])

    def test_a_run_is_inside_by_its_predicted_effect_and_by_the_measured_one_only_if_asked(self):
        off = {"g_pred": 0.039, "gravity": False, "g_eff": 0.0}
        on = {"g_pred": 0.024, "gravity": True, "g_eff": 0.0302}
        self.assertFalse(reanalysis.in_envelope(off))  # gravity off because its effect was 3 % or more
        self.assertTrue(reanalysis.in_envelope(on))
        self.assertFalse(reanalysis.in_envelope(on, measured=True))
        self.assertFalse(reanalysis.in_envelope({"g_pred": None}))


class MapFits(unittest.TestCase):
    @staticmethod
    def bed(r, w, ad, a0r, phi, seed=1):
        u = 1.31 / (math.sqrt(ad) * a0r)
        return {"r": r, "w": w, "E": 1e10, "ad": ad, "a0R": a0r, "u_vc": u, "phi": phi, "z": 2 + phi, "seed": seed,
                "settled": True, "valid": True}

    def test_the_seed_scatter_is_the_pooled_sd_of_runs_of_one_spec(self):
        rows = [self.bed(1, 30, 3, 0.05, 0.45), self.bed(1, 30, 3, 0.05, 0.47, seed=2),
                self.bed(5, 30, 3, 0.03, 0.50), self.bed(5, 30, 3, 0.03, 0.54, seed=2), self.bed(10, 30, 3, 0.02, 0.6)]
        sd, dof = reanalysis.pooled_sd(rows, "phi")
        self.assertEqual(dof, 2)
        self.assertAlmostEqual(sd, math.sqrt((2 * 0.01 ** 2 + 2 * 0.02 ** 2) / 2))

    def test_least_squares_recovers_a_polynomial_with_and_without_a_constant(self):
        xs = [0.1 * k for k in range(30)]
        self.assertEqual([round(c, 9) for c in reanalysis.lstsq([[1.0, x, x * x] for x in xs], [2 - x + 0.5 * x * x for x in xs])],
                         [2.0, -1.0, 0.5])
        self.assertEqual([round(c, 9) for c in reanalysis.lstsq([[x, x * x] for x in xs], [0.3 * x - 0.02 * x * x for x in xs])],
                         [0.3, -0.02])

    def test_beds_set_by_two_numbers_are_fitted_by_two_and_not_by_ad_alone(self):
        rows = []
        for r, a0r in ((1, 0.05), (5, 0.03), (10, 0.02), (50, 0.01)):
            for ad in (1.0, 3.0, 10.0, 30.0, 96.0):
                x, y = math.log(ad), math.log(a0r)
                rows.append(self.bed(r, 30, ad, a0r, 0.6 - 0.05 * x - 0.01 * x * x + 0.08 * (y + 3.5) * (1 + 0.1 * x)))
        fits = {n: m for n, _, m in reanalysis.map_fits(rows)["phi"]["models"]}
        self.assertLess(fits["ln Ad, ln a0/R"]["rms"], 1e-9)
        self.assertLess(fits["ln Ad, ln a0/R"]["logo_rms"], 1e-9)  # each group predicted from the others exactly
        self.assertGreater(fits["ln Ad alone"]["rms"], 0.03)


class EndPoint(unittest.TestCase):
    def test_the_python_branch_matches_the_librarys_published_numbers(self):
        self.assertLess(reanalysis.self_check(), 1e-6)

    def test_points_on_a_curve_through_the_ballistic_end_prefer_it(self):
        pts = [(z, 0.15 + 0.12 * (z - 2) + 0.01 * (z - 2) ** 2) for z in (2.2, 2.5, 2.8, 3.1, 3.4, 3.7)]
        pts = [(z, p + (0.002 if k % 2 else -0.002)) for k, (z, p) in enumerate(pts)]
        t = reanalysis.end_point_test(pts, None, {}, "quadratic")
        self.assertGreater(t["daic"], 2)
        self.assertEqual(reanalysis.preference(t["daic"]), "ballistic")
        self.assertAlmostEqual(t["free"]["phi2"], 0.15, delta=0.01)
        self.assertTrue(t["band"]["phi_low"] < 0.15 < t["band"]["phi_high"])

    def test_an_end_point_is_preferred_only_if_every_form_and_treatment_says_so(self):
        def analysis(*daics):
            return {"subsets": {"all": {f: {"daic": d} for f, d in zip(("eos", "quadratic"), daics[:2])},
                                "single-valued": {f: {"daic": d} for f, d in zip(("eos", "quadratic"), daics[2:])}}}
        self.assertEqual(reanalysis.end_point_verdict(analysis(-14, -3, -5, -2.5)), "MLP preferred")
        self.assertEqual(reanalysis.end_point_verdict(analysis(-14, 9.6, 17, 3.9)), "not decided")
        self.assertEqual(reanalysis.end_point_verdict(analysis(-14, -1, -5, -3)), "not decided")  # one form undecided

    def test_c3_is_judged_by_the_librarys_rule(self):
        self.assertEqual(reanalysis.c3_verdict({"c3": 1.26, "c3_se": 0.046}), "differs")
        self.assertEqual(reanalysis.c3_verdict({"c3": 1.0, "c3_se": 0.021}), "consistent")
        self.assertEqual(reanalysis.c3_verdict({"c3": 1.2, "c3_se": 0.3}), "not established")


class FiguresHoldEveryPoint(unittest.TestCase):
    def test_the_log_range_holds_the_low_ad_points_and_a_point_outside_is_refused(self):
        lo, hi = reanalysis_figures.log_range([0.001, 0.003, 0.01, 96.0])
        self.assertTrue(lo < 0.001 and hi > 96.0)
        self.assertEqual(reanalysis_figures.decades(lo, hi), [0.001, 0.01, 0.1, 1.0, 10.0, 100.0])
        ax = report.svg.Axes(0, 0, 100, 100, (lo, hi), (0.0, 0.7), xlog=True)
        reanalysis_figures.inside_or_raise(ax, [(0.001, 0.59), (96.0, 0.18)], "fig")
        with self.assertRaises(ValueError):
            reanalysis_figures.inside_or_raise(ax, [(0.0001, 0.59)], "fig")


if __name__ == "__main__":
    unittest.main()
