"""``mcdpr study``: reproduce the thesis' studies, writing figures and summaries under results/."""

from __future__ import annotations




def register(sub) -> None:
    p = sub.add_parser("study", help="reproduce a thesis study (figures under results/)",
                       description="Reproduce a study of the thesis. 'tda': tensions and normalised "
                       "ZMP along the three test trajectories of thesis 3.4, classical CDPR against "
                       "MCDPR distribution.")
    p.add_argument("name", choices=["tda"], help="which study")
    p.add_argument("--out", default=None, help="output directory (default results/<name>_study)")
    p.add_argument("--samples", type=int, default=1001, help="samples per trajectory (default 1001)")
    p.set_defaults(func=run)


def run(args) -> int:
    from planner.errors import InputError
    from planner.studies.tda_study import run_study

    if args.samples < 2:
        raise InputError("--samples", "", f"need at least 2 samples, got {args.samples}")
    out = args.out or f"results/{args.name}_study"
    summary = run_study(out, samples=args.samples)
    for key, s in summary["cases"].items():
        for kind in ("cdpr", "mcdpr"):
            k = s[kind]
            print(f"{key:<20} {kind:<6} feasible {100 * k['feasible_fraction']:5.1f}%  "
                  f"tipped: {', '.join(k['tipped_bases']) or 'none':<12} "
                  f"ZMP in [{k['zmp_normalized_min']:.3f}, {k['zmp_normalized_max']:.3f}]  "
                  f"largest tension step {max(k['max_tension_jump_N'].values()):.3f} N")
    print(f"figures and summary written to {out}/")
    return 0


__all__ = ["run", "register"]
