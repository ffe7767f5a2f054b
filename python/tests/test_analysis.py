# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""lara.analysis against statsmodels and brute force, on hand-made data, and the report's
determinism."""
import itertools
import math

import numpy as np
import pytest

pd = pytest.importorskip("pandas")
sm = pytest.importorskip("statsmodels.api")
smf = pytest.importorskip("statsmodels.formula.api")
patsy = pytest.importorskip("patsy")
stats = pytest.importorskip("scipy.stats")
pytest.importorskip("matplotlib")

from lara.analysis import (Factor, Response, Study, anova, best_subsets, design_matrix, fit,  # noqa: E402
                           learning_profiles, robustness_table, select_model, terms, write_report)

RTOL = 1e-9


def factorial(factors, replications, response, seed):
    """A full factorial design, replicated, with response(levels dict, rng) per run."""
    rng = np.random.default_rng(seed)
    rows = []
    for point, combo in enumerate(itertools.product(*(f.levels for f in factors))):
        levels = dict(zip((f.name for f in factors), combo))
        for rep in range(replications):
            rows.append({"point": point, "replication": rep, "seed": 1000 * point + rep, **levels,
                         "y": response(levels, rng)})
    return pd.DataFrame(rows)


def categorical(runs, factors):
    """The runs with each factor a pandas Categorical in design order, so that patsy's C(a, Sum)
    uses the same level order (and the same last level) as lara.analysis."""
    out = runs.copy()
    for f in factors:
        out[f.name] = pd.Categorical(out[f.name], categories=list(f.levels))
    return out


def patsy_term(term):
    return ":".join(f"C({name}, Sum)" for name in term)


# Three factors with 2-3 levels; "b"'s design order is not alphabetical, so its last level ("hi")
# is not the one patsy would pick by sorting.
ABC = (Factor("a", ("a0", "a1")), Factor("b", ("lo", "mid", "hi")), Factor("c", ("c0", "c1")))


def abc_response(levels, rng):
    y = 5.0 + (1.5 if levels["a"] == "a1" else 0.0) + {"lo": 0.0, "mid": 0.8, "hi": -0.6}[levels["b"]]
    if levels["a"] == "a1" and levels["b"] == "hi":
        y += 1.0
    return y + rng.normal(0.0, 1.0)


def brute_force_best_subsets(runs, factors, max_order, hierarchical):
    """Every subset of terms fitted by statsmodels OLS on patsy's sum-coded columns; the best
    subset per number of parameters, with its RSS, R², adjusted R² and Mallows' Cp."""
    data = categorical(runs, factors)
    formula = "(" + " + ".join(f"C({f.name}, Sum)" for f in factors) + f")**{max_order}"
    X = patsy.dmatrix(formula, data, return_type="dataframe")
    slices = X.design_info.term_name_slices
    candidates = [t for k in range(1, max_order + 1) for t in itertools.combinations([f.name for f in factors], k)]
    y = data["y"].to_numpy()
    full = sm.OLS(y, X).fit()
    sigma2_full, n = full.scale, len(y)
    best = {}
    for mask in itertools.product([False, True], repeat=len(candidates)):
        chosen = [t for t, keep in zip(candidates, mask) if keep]
        if hierarchical and any(set(s) not in [set(u) for u in chosen]
                                for t in chosen if len(t) > 1 for s in itertools.combinations(t, len(t) - 1)):
            continue
        cols = [0] + [c for t in chosen for c in range(slices[patsy_term(t)].start, slices[patsy_term(t)].stop)]
        model = sm.OLS(y, X.iloc[:, cols]).fit()
        p = len(cols)
        if p not in best or model.ssr < best[p]["rss"]:
            r2 = model.rsquared if chosen else 0.0
            best[p] = {"terms": frozenset(chosen), "rss": model.ssr, "r2": r2,
                       "adj_r2": 1 - (1 - r2) * (n - 1) / (n - p), "cp": model.ssr / sigma2_full - n + 2 * p}
    return best


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("hierarchical", [True, False])
def test_best_subsets_equals_brute_force_enumeration(seed, hierarchical):
    runs = factorial(ABC, 3, abc_response, seed)
    table = best_subsets(runs, "y", ABC, max_order=2, hierarchical=hierarchical)
    expected = brute_force_best_subsets(runs, ABC, 2, hierarchical)
    assert list(table["p"]) == sorted(expected)
    for row in table.itertuples():
        want = expected[row.p]
        assert frozenset(row.terms) == want["terms"], f"p={row.p}"
        assert row.rss == pytest.approx(want["rss"], rel=RTOL)
        assert row.r2 == pytest.approx(want["r2"], rel=RTOL, abs=1e-12)
        assert row.adj_r2 == pytest.approx(want["adj_r2"], rel=RTOL, abs=1e-12)
        assert row.cp == pytest.approx(want["cp"], rel=RTOL)
    # The full model's Cp is its number of parameters; the intercept-only model is p = 1.
    assert table["cp"].iloc[-1] == pytest.approx(table["p"].iloc[-1], rel=RTOL)
    assert table["terms"].iloc[0] == ()


def test_select_model_applies_the_rule_and_breaks_ties_by_size():
    table = pd.DataFrame({"p": [1, 2, 3, 4], "terms": [(), (("a",),), (("a",), ("b",)), (("a",), ("b",), ("c",))],
                          "adj_r2": [0.0, 0.5, 0.7, 0.7], "cp": [30.0, 2.5, 2.5, 4.0]})
    assert select_model(table, "cp") == (("a",),)
    assert select_model(table, "adj_r2") == (("a",), ("b",))
    with pytest.raises(ValueError, match="rule"):
        select_model(table, "aic")


def test_best_subsets_selects_the_true_effects():
    # Only a has an effect. Over ten seeds both rules always keep a (noise terms may come along,
    # more often under adjusted R², the more liberal rule); at seed 4 both choose exactly a.
    for seed in range(10):
        runs = factorial(ABC, 4, lambda lv, rng: (3.0 if lv["a"] == "a1" else 0.0) + rng.normal(0, 0.5), seed)
        table = best_subsets(runs, "y", ABC)
        for rule in ("cp", "adj_r2"):
            assert ("a",) in select_model(table, rule), (seed, rule)
        if seed == 4:
            assert select_model(table, "cp") == select_model(table, "adj_r2") == (("a",),)


def test_best_subsets_refuses_too_many_subsets():
    six = tuple(Factor(n, ("0", "1")) for n in "abcdef")
    runs = factorial(six, 1, lambda lv, rng: rng.normal(), seed=0)
    assert len(terms(six, 2)) == 21
    with pytest.raises(ValueError, match="2\\^21"):
        best_subsets(runs, "y", six, max_order=2, hierarchical=False)


def test_terms_and_deviation_coding():
    assert terms(ABC, 2) == [("a",), ("b",), ("c",), ("a", "b"), ("a", "c"), ("b", "c")]
    assert terms(ABC, 5)[-1] == ("a", "b", "c")
    runs = pd.DataFrame({"a": ["a0", "a1", "a0"], "b": ["lo", "mid", "hi"]})
    X, names = design_matrix(runs, ABC, [("a",), ("b",), ("a", "b")])
    assert names == ["Intercept", "C(a, Sum)[S.a0]", "C(b, Sum)[S.lo]", "C(b, Sum)[S.mid]",
                     "C(a, Sum)[S.a0]:C(b, Sum)[S.lo]", "C(a, Sum)[S.a0]:C(b, Sum)[S.mid]"]
    np.testing.assert_array_equal(X, [[1, 1, 1, 0, 1, 0],
                                      [1, -1, 0, 1, 0, -1],
                                      [1, 1, -1, -1, -1, -1]])


# Two 3-level factors: their interaction has 4 columns, so the column order must match patsy's.
BD = (ABC[1], Factor("d", ("d2", "d0", "d1")))


def bd_response(levels, rng):
    y = {"lo": 0.0, "mid": 0.8, "hi": -0.6}[levels["b"]] + (0.7 if levels["d"] == "d0" else 0.0)
    return y + (1.2 if (levels["b"], levels["d"]) == ("mid", "d1") else 0.0) + rng.normal(0.0, 1.0)


@pytest.mark.parametrize("factors, formula, shape", [
    (ABC, "y ~ C(a, Sum) * C(b, Sum) * C(c, Sum)", (24, 12, 12)),
    (BD, "y ~ C(b, Sum) * C(d, Sum)", (18, 9, 9))])
def test_fit_equals_statsmodels_ols(factors, formula, shape):
    runs = factorial(factors, 2, abc_response if factors is ABC else bd_response, seed=11)
    model = terms(factors, 3)
    result = fit(runs, "y", factors, model)
    ref = smf.ols(formula, categorical(runs, factors)).fit()
    assert sorted(result.coef.index) == sorted(ref.params.index)
    assert "C(b, Sum)[S.hi]" not in result.coef.index  # "hi" is b's last level in design order
    for name in ref.params.index:
        assert result.coef[name] == pytest.approx(ref.params[name], rel=RTOL, abs=1e-12), name
        assert result.std_err[name] == pytest.approx(ref.bse[name], rel=RTOL), name
        assert result.p_values[name] == pytest.approx(ref.pvalues[name], rel=1e-7, abs=1e-14), name
    np.testing.assert_allclose(result.fitted, ref.fittedvalues, rtol=RTOL)
    np.testing.assert_allclose(result.residuals, ref.resid, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(result.leverage, ref.get_influence().hat_matrix_diag, rtol=1e-8)
    assert (result.n, result.p, result.df_resid) == shape
    assert result.rss == pytest.approx(ref.ssr, rel=RTOL)
    assert result.r2 == pytest.approx(ref.rsquared, rel=RTOL)
    assert result.adj_r2 == pytest.approx(ref.rsquared_adj, rel=RTOL)
    assert result.sigma2 == pytest.approx(ref.scale, rel=RTOL)


@pytest.mark.parametrize("drop", [0, 5])
def test_anova_equals_statsmodels_anova_lm(drop):
    runs = factorial(ABC, 3, abc_response, seed=5)
    runs = runs.drop(index=runs.index[::7][:drop])  # drop > 0: unbalanced, still type II
    model = terms(ABC, 2)
    table = anova(runs, "y", ABC, model)
    formula = "y ~ (C(a, Sum) + C(b, Sum) + C(c, Sum))**2"
    ref = sm.stats.anova_lm(smf.ols(formula, categorical(runs, ABC)).fit(), typ=2)
    assert list(table.index) == ["a", "b", "c", "a:b", "a:c", "b:c", "Residual"]
    for term in model + ["Residual"]:
        want = ref.loc["Residual" if term == "Residual" else patsy_term(term)]
        got = table.loc["Residual" if term == "Residual" else ":".join(term)]
        assert got["df"] == want["df"]
        assert got["sum_sq"] == pytest.approx(want["sum_sq"], rel=1e-8)
        if term != "Residual":
            assert got["F"] == pytest.approx(want["F"], rel=1e-8)
            assert got["p_value"] == pytest.approx(want["PR(>F)"], rel=1e-7)
    tss = ((runs["y"] - runs["y"].mean()) ** 2).sum()
    np.testing.assert_allclose(table["share"], table["sum_sq"] / tss, rtol=RTOL)
    if drop == 0:  # balanced: the terms and the residual split the total sum of squares
        assert table["share"].sum() == pytest.approx(1.0, rel=1e-9)


LEARNER = Factor("learner", ("A", "B", "C"))
TERRAIN = Factor("terrain", ("flat", "rough"), role="environment")
# Cell means: A 1/5, B 2/3, C 3/4 on flat/rough; each cell has two runs, mean -/+ 0.5.
CELLS = {("A", "flat"): 1.0, ("A", "rough"): 5.0, ("B", "flat"): 2.0, ("B", "rough"): 3.0,
         ("C", "flat"): 3.0, ("C", "rough"): 4.0}


def robustness_runs():
    rows = []
    for point, ((learner, terrain), mean) in enumerate(CELLS.items()):
        for rep, delta in enumerate((-0.5, 0.5)):
            rows.append({"point": point, "replication": rep, "seed": rep, "learner": learner, "terrain": terrain,
                         "cost": mean + delta})
    return pd.DataFrame(rows)


def test_robustness_table_on_hand_made_data():
    rob = robustness_table(robustness_runs(), "cost", (LEARNER, TERRAIN))
    t = rob.table
    assert list(t["learner"]) == ["B", "A", "C"]  # by mean over environments, best first
    assert list(t["terrain=flat"]) == [2.0, 1.0, 3.0]
    assert list(t["terrain=rough"]) == [3.0, 5.0, 4.0]
    assert list(t["mean"]) == [2.5, 3.0, 3.5]
    assert list(t["worst"]) == [3.0, 5.0, 4.0]
    assert list(t["spread"]) == [1.0, 4.0, 1.0]
    assert list(t["rank terrain=flat"]) == [2, 1, 3]
    assert list(t["rank terrain=rough"]) == [1, 3, 2]
    # Interaction SS by hand: cell means minus the additive fit are -1, 1 / .5, -.5 / .5, -.5, two runs
    # each, so SS = 6 on 2 df; the residual mean square is 12 * 0.25 / 6 = 0.5; F = 3 / 0.5 = 6.
    assert list(rob.interactions.index) == ["learner:terrain"]
    assert rob.interactions.loc["learner:terrain", "F"] == pytest.approx(6.0, rel=1e-12)
    assert rob.interactions.loc["learner:terrain", "p_value"] == pytest.approx(stats.f.sf(6.0, 2, 6), rel=1e-12)

    higher = robustness_table(robustness_runs(), "cost", (LEARNER, TERRAIN), lower_is_better=False).table
    assert list(higher["learner"]) == ["C", "A", "B"]
    assert list(higher["worst"]) == [3.0, 1.0, 2.0]
    assert list(higher["rank terrain=rough"]) == [2, 1, 3]

    with pytest.raises(ValueError, match="environment factor"):
        robustness_table(robustness_runs(), "cost", (LEARNER, Factor("terrain", ("flat", "rough"))))
    missing = robustness_runs().query("not (learner == 'B' and terrain == 'rough')")
    with pytest.raises(ValueError, match="learner=B"):
        robustness_table(missing.assign(cost=missing["cost"]), "cost", (LEARNER, TERRAIN))


def test_learning_profiles_on_hand_made_data():
    a = Factor("a", ("x", "y"))
    e = Factor("e", ("p", "q"), role="environment")
    rows = []
    # a=x, trial 1: 1, 2, 3, 4 over (e, replication); trial 2: all 5. a=y: one replication only.
    for (env, rep), v1 in zip(itertools.product("pq", (1, 2)), (1.0, 2.0, 3.0, 4.0)):
        rows += [{"a": "x", "e": env, "replication": rep, "trial": 1, "cost": v1},
                 {"a": "x", "e": env, "replication": rep, "trial": 2, "cost": 5.0}]
    rows += [{"a": "y", "e": "p", "replication": 1, "trial": 1, "cost": 7.0}]
    table = learning_profiles(pd.DataFrame(rows[::-1]), (a, e), "cost")
    assert list(table.columns) == ["a", "trial", "n", "mean", "sd", "ci95"]
    assert list(zip(table["a"], table["trial"], table["n"])) == [("x", 1, 4), ("x", 2, 4), ("y", 1, 1)]
    sd = math.sqrt(((1.5 ** 2 + 0.5 ** 2) * 2) / 3)  # deviations from 2.5
    t975_3 = 3.182446305284263  # Student t, 3 df, 97.5% (tables)
    assert table["mean"].tolist()[:2] == [2.5, 5.0]
    assert table["sd"].iloc[0] == pytest.approx(sd, rel=1e-12)
    assert table["ci95"].iloc[0] == pytest.approx(t975_3 * sd / 2, rel=1e-9)
    assert table["ci95"].iloc[1] == 0.0
    assert table["mean"].iloc[2] == 7.0 and math.isnan(table["ci95"].iloc[2])
    with pytest.raises(ValueError, match="more than one row"):
        learning_profiles(pd.DataFrame(rows + rows[:1]), (a, e), "cost")


def synthetic_study(shuffle_seed=None):
    """learner has a large effect on cost, trace none; terrain is an environment."""
    learner = Factor("learner", ("table", "tiles", "cases"))
    trace = Factor("trace", ("off", "on"))
    terrain = Factor("terrain", ("flat", "rough"), role="environment")
    factors = (learner, trace, terrain)
    effect = {"table": 0.0, "tiles": 3.0, "cases": -2.0}
    rng = np.random.default_rng(2024)
    runs, profiles = [], []
    for point, (lv, tr, te) in enumerate(itertools.product(learner.levels, trace.levels, terrain.levels)):
        for rep in range(4):
            final = 10.0 + effect[lv] + (1.0 if te == "rough" else 0.0)
            runs.append({"point": point, "replication": rep, "seed": 100 + rep, "learner": lv, "trace": tr,
                         "terrain": te, "cost": final + rng.normal(0, 1.0), "success": 0.8 - 0.02 * effect[lv]
                         + rng.normal(0, 0.05)})
            for trial in range(1, 11):
                profiles.append({"learner": lv, "trace": tr, "terrain": te, "replication": rep, "trial": trial,
                                 "cost": final + 5.0 * math.exp(-trial / 3) + rng.normal(0, 0.5),
                                 "steps": 100.0 / trial + rng.normal(0, 2.0)})
    runs, profiles = pd.DataFrame(runs), pd.DataFrame(profiles)
    if shuffle_seed is not None:
        runs = runs.sample(frac=1.0, random_state=shuffle_seed)
        profiles = profiles.sample(frac=1.0, random_state=shuffle_seed)
    return Study(name="synthetic", title="Synthetic study", factors=factors,
                 responses=(Response("cost", "mean cost over trials 41-50", "maturity"),
                            Response("success", "fraction of successful trials", lower_is_better=False)),
                 runs=runs, profiles=profiles, profile_metrics=("cost", "steps"))


def test_write_report_is_deterministic_and_names_what_matters(tmp_path):
    first = write_report(synthetic_study(), tmp_path / "first")
    second = write_report(synthetic_study(shuffle_seed=3), tmp_path / "second")
    assert first == tmp_path / "first" / "report.md"
    files = sorted(p.name for p in first.parent.iterdir())
    assert files == ["profile-cost.png", "profile-steps.png", "report.md", "residuals-cost.png",
                     "residuals-success.png"]  # and no temporary files left behind
    assert sorted(p.name for p in second.parent.iterdir()) == files
    for name in files:
        assert (tmp_path / "first" / name).read_bytes() == (tmp_path / "second" / name).read_bytes(), name
    text = first.read_text(encoding="utf-8")
    for name in files[:2] + files[3:]:
        assert f"]({name})" in text
        assert (first.parent / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"Software" not in (first.parent / "residuals-cost.png").read_bytes()
    cost = text[text.index("## cost"):text.index("## success")]
    assert ("* design factors that matter (p < 0.05, alone or in an interaction): learner; "
            "no detectable effect: trace.") in cost
    assert "* environment factors that matter (p < 0.05, alone or in an interaction): terrain; " in cost
    matters = [line.split("|")[1].strip() for line in cost.splitlines() if line.endswith("| yes |")
               and line.count("|") == 9]
    assert "learner" in matters and "trace" not in matters
    assert "### Robustness of success across environments (higher is better)" in text


def test_bad_input_is_refused_with_the_field_named():
    runs = factorial(ABC, 2, abc_response, seed=0)
    model = terms(ABC, 1)
    with pytest.raises(ValueError, match="response 'y'.*NaN"):
        fit(runs.assign(y=runs["y"].where(runs.index != 3, np.nan)), "y", ABC, model)
    with pytest.raises(ValueError, match="response 'y'.*NaN or infinite"):
        best_subsets(runs.assign(y=runs["y"].where(runs.index != 3, np.inf)), "y", ABC)
    with pytest.raises(ValueError, match="factor 'b'.*'medium'"):
        fit(runs.assign(b=runs["b"].replace("mid", "medium")), "y", ABC, model)
    with pytest.raises(ValueError, match="response 'cost': no such column"):
        fit(runs, "cost", ABC, model)
    with pytest.raises(ValueError, match="factor 'c': no such column"):
        anova(runs.drop(columns="c"), "y", ABC, model)
    with pytest.raises(ValueError, match="factor 'b'.*\\['hi'\\] have no runs"):
        fit(runs[runs["b"] != "hi"], "y", ABC, model)
    with pytest.raises(ValueError, match="factor 'a'.*have no runs"):
        fit(runs[runs["a"] == "a0"], "y", ABC, model)
    single = factorial(ABC, 1, abc_response, seed=0)
    with pytest.raises(ValueError, match="response 'y'.*12 parameters for 12 runs.*no residual degrees"):
        fit(single, "y", ABC, terms(ABC, 3))
    with pytest.raises(ValueError, match="every run has the value"):
        fit(runs.assign(y=1.0), "y", ABC, model)
    with pytest.raises(ValueError, match="factor 'a': levels"):
        Factor("a", ("only",))
    with pytest.raises(ValueError, match="role"):
        Factor("a", ("x", "y"), role="nuisance")
    with pytest.raises(ValueError, match="select"):
        Study("s", "S", ABC, (), runs, select="aic")
