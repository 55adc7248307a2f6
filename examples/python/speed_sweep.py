"""Railcar speed sweep into a pandas table and a matplotlib figure.

The railcar (system B, preset ``railcar-b``) runs over the same 88.26 m of
jointed track at 40 to 120 km/h: the speed sets the motion and, through a
derived key, the run time. The torque-arm force ``F_t1`` and the cardan
torque ``M_cardan`` are tabulated per speed and plotted.

    python examples/python/speed_sweep.py [OUT.png]
"""

import sys

import trackdyn

table = trackdyn.sweep(
    trackdyn.preset("railcar-b"),
    ["v_kmh=40:120:20"],
    derive=["motion.coefficients=[0, v_kmh/3.6]", "simulation.t_end_s=88.26/(v_kmh/3.6)"],
    analysis="run",
    channels=["F_t1", "M_cardan"],
    progress="tqdm" if "--tqdm" in sys.argv else None,
)
df = table.to_pandas()  # needs pandas
cols = ["v_kmh", "status", "F_t1.peak_abs", "F_t1.std", "M_cardan.peak_abs", "M_cardan.std"]
print(df[cols].to_string(index=False))
print("units:", {c: df.attrs["units"][c] for c in cols[2:]})

out = next((a for a in sys.argv[1:] if a.endswith(".png")), None)
if out:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
    for a, ch in zip(ax, ["F_t1", "M_cardan"]):
        a.plot(df["v_kmh"], df[f"{ch}.peak_abs"] / 1e3, "o-", label="peak |y|")
        a.plot(df["v_kmh"], df[f"{ch}.std"] / 1e3, "s--", label="std")
        a.set_xlabel("v [km/h]")
        a.set_ylabel(f"{ch} [k{df.attrs['units'][ch + '.std']}]")
        a.legend()
    fig.suptitle("railcar-b over 88.26 m of jointed track")
    fig.savefig(out, dpi=100)
    print("figure:", out)
