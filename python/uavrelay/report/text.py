"""The text of report.md (``uavrelay report``): tables and the comparison with the paper.

``render_markdown(r, paper_episodes)`` turns what write_report
computed into markdown. Numbers are printed as measured; a paper value that
our runs do not reproduce is said so, with the difference.
"""
from __future__ import annotations

import datetime
import math
import shlex

import numpy as np

from .. import _core
from ..analysis import t_interval
from .benchmark_section import markdown as benchmark_markdown
from .config_table import agent_rows, env_rows

PAPER_VARIANCE = {0.96: 0.07, 0.98: 0.11, 0.995: 0.22}
PAPER_MAE_DB = 3.0
RELATIVE_MATCH = 0.20  # "reproduced" without an interval: within 20% of the paper's value


def f(x, fmt=".1f", na="n/a"):
    try:
        if x is None or not np.isfinite(float(x)):
            return na
    except (TypeError, ValueError):
        return na
    return format(float(x), fmt)


def ci(mean, lo, hi, fmt=".1f"):
    if not np.isfinite(lo) or not np.isfinite(hi):
        return f(mean, fmt)
    return f"{f(mean, fmt)} [{f(lo, fmt)}, {f(hi, fmt)}]"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def verdict(ours, paper, lo=math.nan, hi=math.nan):
    """Whether ``ours`` reproduces ``paper``: inside our interval when there
    is one, else within RELATIVE_MATCH of the paper's value."""
    if not np.isfinite(ours):
        return "not measured"
    diff = ours - paper
    rel = f"{diff:+.3g} ({100 * diff / paper:+.0f}%)"
    if np.isfinite(lo) and np.isfinite(hi):
        ok = lo <= paper <= hi
        return f"{'yes' if ok else 'no'}: {rel}, paper value {'inside' if ok else 'outside'} " \
               f"our 95% interval"
    ok = abs(diff) <= RELATIVE_MATCH * abs(paper)
    return f"{'yes' if ok else 'no'}: {rel}"


def _commands(r):
    doc = r["doc"]
    names = ",".join(r["doc"]["variants"])
    seeds = ",".join(str(s) for s in doc.get("seeds", []))
    exp = (f"uavrelay experiment --config CONFIG.yaml --algos {names} --seeds {seeds} "
           f"--episodes {doc.get('episodes')} --out {shlex.quote(str(r['path']))}")
    rep = r["command"] or f"uavrelay report {shlex.quote(str(r['path']))}"
    return ["## Commands", "",
            "The sweep (reconstructed from experiment.json; CONFIG.yaml is experiment.json's "
            "configuration, at the end of this report; `--episodes` and each variant's "
            "overrides apply on top of it, and the section Configuration shows the runs as "
            "they trained):", "", "```", exp, "```", "",
            "This report:", "", "```", rep, "```", ""]


def _config_summary(r):
    docs = r["run_docs"]
    episodes = sorted({int(d["episodes"]) for d in docs.values()})
    variants = [(f"`{n}`", v.get("algorithm"), v.get("overrides") or "")
                for n, v in r["doc"]["variants"].items()]
    return ["## Configuration", "",
            f"As the finished runs trained (each run's run.json, after every override: "
            f"{', '.join(map(str, episodes))} episodes per run), beside the paper's "
            f"(configs/paper.yaml: Tables 2 and 3, and our choices where the paper gives "
            f"none). A reward term whose weight is 0 is off. Experiment written by uavrelay "
            f"{r['doc'].get('library_version')}.", "",
            table(["key", "as run", "paper"], env_rows(docs)), "",
            "Agents: Table 3's keys for every variant, and every other option that differs "
            "from the paper's for the variant's algorithm.", "",
            table(["variant", "key", "as run", "paper"], agent_rows(docs)), "",
            table(["variant", "algorithm", "overrides"], variants), ""]


def _runs(r):
    runs = r["runs"]
    wall = r["wall"]
    rows = []
    for _, x in runs.iterrows():
        t = wall.get((x["variant"], x["seed"]), math.nan) if x["status"] == "done" else math.nan
        rows.append((x["variant"], x["algorithm"], x["seed"], x["status"], x["episodes"],
                     f(t, ".1f"), f(x["wall_time_s"], ".1f"), x.get("blas_core", "") or "",
                     x["error"] or ""))
    done = runs[runs["status"] == "done"]
    total = float(np.nansum([wall.get((v, s), math.nan) for v, s in
                             zip(done["variant"], done["seed"])]))
    lines = ["## Runs", "", f"{len(done)} finished of {len(runs)} planned or found; training "
             f"time summed over finished runs {total:.1f} s (episodes.csv wall_time_s, across "
             f"resumes). Only finished runs enter the statistics.", "",
             table(["variant", "algorithm", "seed", "status", "episodes", "training s",
                    "last attempt s (status.json)", "BLAS kernels (run.json)", "error"],
                   rows), ""]
    if r["skipped"]:
        lines += ["Skipped:", ""] + [f"- {s}" for s in r["skipped"]] + [""]
    return lines


def ratio_name(q):
    """The one name every ratio of the report goes by."""
    return f"episodes to convergence, {q['numerator']} / {q['denominator']}"


def ratio_text(q):
    """The one way every ratio of the report is printed: ratio [lower, upper]."""
    return f"{f(q['ratio'], '.2f')} [{f(q['lower'], '.2f')}, {f(q['upper'], '.2f')}]"


def _bound_text(q):
    return {"exact": "every run converged", "lower": "a lower bound: numerator runs did not "
            "converge and count at their length", "upper": "an upper bound: denominator runs "
            "did not converge and count at their length", "none": "not a measurement: runs of "
            "both variants did not converge and count at their length"}[q["bound"]]


def definition(r):
    """The convergence definition, stated once, with its link."""
    a = r["conv"].attrs
    return (f"a run converges at the first evaluation after which the moving average of "
            f"{a['eval_window']} consecutive greedy evaluations stays at or above "
            f"{100 * a['fraction']:g}% of its scenario's oracle-flight return to the end of "
            f"the run ([oracle-flight convergence]({r['definition_link']})); a run that never "
            f"gets there, or falls back below, has not converged.")


def _link(r):
    return f"[oracle-flight convergence]({r['definition_link']})"


def _convergence(r, paper_episodes):
    conv = r["conv"]
    rows = []
    for _, x in conv.iterrows():
        note = "" if x["converged"] == x["runs"] else \
            f"{x['runs'] - x['converged']} of {_count(x['runs'], 'run')} did not converge"
        rows.append((x["variant"], x["runs"], x["converged"],
                     ci(x["mean"], x["lower"], x["upper"]), f(x["median"]),
                     f(x["mean_censored"]), paper_episodes.get(x["variant"], ""), note))
    text = definition(r)
    lines = ["## Episodes to convergence", "", text[0].upper() + text[1:], "",
             table(["variant", "runs", "converged", "mean episodes [95% t-interval] "
                    "(converged runs)", "median", "mean, not-converged at run length",
                    "paper", "note"], rows), ""]
    for q in r["ratios"]:
        lines += [f"Ratio of mean {ratio_name(q)} ({_link(r)}): **{ratio_text(q)}**, 95% "
                  f"{q['method']} "
                  f"({q['n_boot']} resamples, seed {q['seed']}, "
                  f"{'paired' if q['paired'] else 'unpaired'}; {_bound_text(q)}; not "
                  f"converged: {q['not_converged_numerator']} {q['numerator']}, "
                  f"{q['not_converged_denominator']} {q['denominator']}).", ""]
    return lines


def _final(r):
    rows = [(x["variant"], x["runs"], ci(x["mean"], x["lower"], x["upper"], ".3f"),
             ci(x["eval_mean"], x["eval_lower"], x["eval_upper"], ".3f"),
             f(x["min_user_power_dbm"])) for _, x in r["final"].iterrows()]
    last = r["final"].attrs.get("last", 10)
    return ["## Final reward", "", f"Mean return of the last {last} training episodes (with "
            f"exploration noise) and the return of the last evaluation (greedy), mean and 95% "
            f"t-interval over seeds; weakest-user power over the last {last} episodes.", "",
            table(["variant", "runs", f"return, last {last} episodes", "last evaluation return",
                   "weakest user (dBm)"], rows), ""]


def _oracle(r):
    o = r["oracle"]
    if o is None:
        return ["## Against the scenario oracle", "", f"Skipped ({r['oracle_skipped']}).", ""]
    rows = []
    for v, g in o.groupby("variant", sort=False):
        frac = g["oracle_fraction"]
        rows.append((v, len(g), f(frac.mean(), ".3f") if frac.notna().all() else
                     "n/a (oracle hover reward <= 0)", f(g["min_power_gap_db"].mean()),
                     f(g["min_user_power_dbm"].mean()), f(g["oracle_min_user_power_dbm"].mean())))
    return ["## Against the scenario oracle", "",
            f"Each finished run's final policy, greedy, for "
            f"{_count(o['episodes'].iloc[0], 'evaluation episode')} (uavrelay.Agent.evaluate). "
            f"Fraction = final hover reward / the oracle's (undefined with the printed r3, "
            f"whose hover reward is negative); gap = the oracle's best weakest-user power "
            f"minus the policy's.", "",
            table(["variant", "runs", "oracle fraction", "min-power gap (dB)",
                   "weakest user (dBm)", "oracle's weakest user (dBm)"], rows), ""]


def _ablation(r):
    t = r["ablation"]
    if not len(t):
        return ["## Ablations", "", "The experiment has no ablation variants (etd3-no_*).", ""]
    rows = [(x["variant"], x["element"], f"{x['converged']}/{x['runs']}", f(x["convergence"]),
             ci(x["delta_convergence"], x["delta_lower"], x["delta_upper"]),
             f(x["final"], ".3f"), f(x["delta_final"], "+.3f"), x["verdict"])
            for _, x in t.iterrows()]
    return ["## Ablations", "", f"E-TD3 with one element removed against full E-TD3 "
            f"({f(t.attrs['reference_convergence'])} episodes to convergence ({_link(r)}), "
            f"final return "
            f"{f(t.attrs['reference_final'], '.3f')}); not-converged runs count at their length; "
            f"delta = ablation - E-TD3 with a 95% bootstrap interval over seeds. A positive delta "
            f"whose interval excludes 0 means the element buys speed-up.", "",
            table(["variant", "removed", "converged", "episodes", "delta episodes [95%]",
                   "final return", "delta final", "verdict"], rows), "",
            "![E-TD3 ablations](ablation_curves.png)", ""]


def _pca(r):
    p = r["pca"]
    rows = [(f"{100 * t:g}%", f"{100 * PAPER_VARIANCE[t]:g}%", f(100 * p["fraction_at"][t], ".1f")
             + "%") for t in PAPER_VARIANCE]
    return ["## PCA of the coverage maps (Fig. 3 and Fig. 5 analogues)", "",
            f"{p['maps']} coverage maps ({p['grid']} x {p['grid']}) of the experiment's terrain, "
            f"radio and powers from random relay positions; {p['n_fit']} fitted, the rest held "
            f"out; `{p['mode']}` mode ({p['n_features']} features).", "",
            table(["explained variance", "paper: features", "ours: features"], rows), "",
            f"Held-out reconstruction MAE: {f(p['mae_chosen'], '.2f')} dB with the experiment's "
            f"compressor ({p['chosen']} components), {f(p['mae_22'], '.2f')} dB at 22% of the "
            f"features; paper about {PAPER_MAE_DB:g} dB.", "",
            "![Fig. 3 analogue](pca_variance.png)", "",
            "![Fig. 5 analogue](reconstruction_mae.png)", ""]


def _paths(r):
    lines = ["## Learned paths", "", "One greedy episode of each variant's first finished seed "
             "on its first evaluation scenario: coverage map of the final position over the "
             "terrain (hillshade, forest outlined), BS (square), users (dots), the relay's path "
             "(red, start circle, end triangle) and the oracle's position (star).", ""]
    for v, ro in r["paths"].items():
        ev = ro["evaluation"]
        lines += [f"### {v} (seed {ro['seed']})", "", f"Return {ro['return']:.3f}, weakest user "
                  f"{ro['min_user_power_dbm']:.1f} dBm (oracle "
                  f"{f(ev['oracle_min_user_power_dbm'])} dBm).", "",
                  f"![{v} learned path](path_{v}.png)", ""]
    missing = r.get("paths_without_checkpoint") or []
    if missing:
        lines += [f"No path for {', '.join(missing)}: the run folders hold no checkpoint "
                  f"(an archive of the histories), so there is no agent to fly.", ""]
    return lines


def _paper(r, paper_episodes):
    conv = r["conv"].set_index("variant")
    episodes = sorted({int(d["episodes"]) for d in r["run_docs"].values()})
    rows = []
    for v, paper in paper_episodes.items():
        name = f"{v}: episodes to convergence ({_link(r)})"
        if v not in conv.index:
            rows.append((name, paper, "not run", "not measured"))
            continue
        x = conv.loc[v]
        ours = ci(x["mean"], x["lower"], x["upper"])
        text = verdict(x["mean"], paper, x["lower"], x["upper"])
        if x["converged"] < x["runs"]:
            text += (f"; {x['runs'] - x['converged']} of {_count(x['runs'], 'run')} did not "
                     f"converge")
        if max(episodes) < paper:
            text += f"; runs of {max(episodes)} episodes cannot show convergence at {paper}"
        rows.append((name, paper, ours, text))
    for q in r["ratios"]:
        num, den = q["numerator"], q["denominator"]
        if num not in paper_episodes or den not in paper_episodes:
            continue
        paper_ratio = paper_episodes[num] / paper_episodes[den]
        rows.append((f"{ratio_name(q)} ({_link(r)})", f"{paper_ratio:.2f}", ratio_text(q),
                     verdict(q["ratio"], paper_ratio, q["lower"], q["upper"])
                     if q["bound"] == "exact" else
                     f"not measured: the ratio is a bound ({_bound_text(q)})"))
    p = r["pca"]
    for t, share in PAPER_VARIANCE.items():
        ours = 100 * p["fraction_at"][t]
        rows.append((f"features for {100 * t:g}% variance", f"{100 * share:g}%",
                     f(ours, ".1f") + "%", verdict(ours, 100 * share)))
    rows.append(("reconstruction MAE (dB), experiment's compressor", f"~{PAPER_MAE_DB:g}",
                 f(p["mae_chosen"], ".2f"), verdict(p["mae_chosen"], PAPER_MAE_DB)))
    return ["## Our numbers beside the paper's", "",
            f"'yes' when the paper's value lies inside our 95% interval, or, without an "
            f"interval, within {100 * RELATIVE_MATCH:g}% of it; differences are ours minus the "
            f"paper's.", "", table(["quantity", "paper", "ours", "reproduced?"], rows), ""]


def _against_baselines(r, paper_episodes):
    """The first lines: each variant's greedy return against the baselines."""
    b = r["baseline_means"]
    conv = r["conv_runs"]
    lines = [f"Greedy evaluation at the end of training, as a fraction of the oracle flight "
             f"(fly to the scenario oracle's position at full speed, then hover; mean return "
             f"{f(b['oracle_flight'])}; hovering at the start {f(b['hover'])}, the random "
             f"policy {f(b['random'])}):", ""]
    for v in r["variants"]:
        g = conv[conv["variant"] == v]
        if g.empty:
            continue
        m, lo, hi = _t(g["final_fraction"])
        below = int((g["final_return"] < g["hover"]).sum())
        conv_n = int(g["converged"].sum())
        share = (f"{ci(100 * m, 100 * lo, 100 * hi)}% of the oracle flight (95% t-interval)"
                 if np.isfinite(m) else
                 "no greedy evaluation (train.eval_every is longer than the runs)")
        lines.append(f"- **{v}** ({_count(len(g), 'seed')}): {share}; {below} below hovering; "
                     f"{conv_n} of {len(g)} converged"
                     + (f" (mean episode {f(g['convergence_episode'].mean())})" if conv_n else "")
                     + ".")
    for q in r["ratios"]:
        num, den = q["numerator"], q["denominator"]
        paper = (f"; paper: {paper_episodes[num] / paper_episodes[den]:.2f}"
                 if num in paper_episodes and den in paper_episodes else "")
        lines.append(f"- {ratio_name(q)} ({_link(r)}): **{ratio_text(q)}** (95% bootstrap "
                     f"over seeds; {_bound_text(q)}{paper})")
    return lines + ["", f"Convergence, here and in every table below: {definition(r)}", ""]


def _count(n, noun):
    n = int(n)
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _t(values):

    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    if len(values) == 0:
        return math.nan, math.nan, math.nan
    return t_interval(values)


def render_markdown(r, paper_episodes):
    m = r["machine"]
    now = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    lines = [f"# Experiment report: {r.get('name') or r['path'].name}", "",
             f"Generated {now} by uavrelay {_core.__version__} from `{r['path']}`.", "",
             "Figures: " + ", ".join(f"`{v}`" for v in r["figures"].values()) + ".", ""]
    lines += _against_baselines(r, paper_episodes)
    lines += _paper(r, paper_episodes)
    lines += _commands(r)
    lines += ["## Machine", "", f"{m['nproc']} cores ({m['cpu_model']}), {m['platform']}, Python "
              f"{m['python']}; coverage kernel {m['simd_kernel']}, OpenBLAS kernels "
              f"{m['blas_core'] or 'unknown'} (this report's process; each run's are in the "
              f"runs table).", ""]
    lines += _config_summary(r)
    lines += _runs(r)
    lines += ["## Learning curves (Fig. 4 analogue)", "",
              f"Mean return per episode over seeds, each run smoothed by a {r['smooth']}-episode "
              f"trailing moving average; the band is the 95% Student t interval of the mean "
              f"over seeds (none with one seed). Dotted lines: each variant's mean episode of "
              f"convergence over its converged runs ({_link(r)}).", "",
              "![Fig. 4 analogue](learning_curves.png)", ""]
    lines += _convergence(r, paper_episodes)
    lines += _final(r)
    lines += _oracle(r)
    lines += benchmark_markdown(r.get("benchmark"), r.get("benchmark_skipped"))
    lines += _ablation(r)
    lines += _pca(r)
    lines += _paths(r)
    lines += ["## Resolved configuration", "", "<details><summary>config_yaml of "
              "experiment.json (CONFIG.yaml of the sweep, before `--episodes` and the "
              "variants' overrides)</summary>", "", "```yaml",
              r["doc"]["config_yaml"].rstrip(), "```", "", "</details>", ""]
    return "\n".join(lines)
