"""Result classes of the analyses: numpy arrays with their channel names
and units, and ``summary``, the dict the ``trackdyn`` program writes as
JSON for the same analysis (``summary.json``, ``stats.json``,
``spectral.json``, ``loads.json``, ``index.json``, ``sweep.json``).

Arrays are float64 (complex128 for frequency responses). Histories are
laid out ``(time, channel)`` like ``series.csv``. ``to_pandas()`` and
``to_xarray()`` need pandas or xarray, which trackdyn does not require.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "TimeHistory",
    "Statistics",
    "FrequencyResponse",
    "SpectralResponse",
    "LoadStudy",
    "Modes",
    "Matrices",
    "Comparison",
    "SweepResult",
]


def _pandas():
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pandas


def _xarray():
    try:
        import xarray
    except ImportError as e:  # pragma: no cover
        raise ImportError("to_xarray() needs xarray: pip install xarray") from e
    return xarray


class _Channels:
    channels: list[str]
    units: list[str]

    def index(self, name: str) -> int:
        """Column of channel ``name`` (a KeyError names the channels)."""
        try:
            return self.channels.index(name)
        except ValueError:
            raise KeyError(f"no channel {name!r}; channels: {', '.join(self.channels)}") from None

    def unit(self, name: str) -> str:
        """Unit of channel ``name``."""
        return self.units[self.index(name)]


class TimeHistory(_Channels):
    """Channel values against time.

    Attributes:
        time: output times, s, shape ``(n_time,)``.
        values: shape ``(n_time, n_channel)``, each column in its channel's unit.
        channels: channel names; units: their units.
        summary: ``summary.json`` of ``trackdyn run`` (per-channel statistics,
            solver statistics, warnings, scenario hash).
    """

    def __init__(self, time, values, channels, units, summary=None):
        self.time = time
        self.values = values
        self.channels = list(channels)
        self.units = list(units)
        self.summary = summary or {}

    @classmethod
    def _of(cls, d: dict) -> "TimeHistory":
        return cls(d["time"], d["values"], d["channels"], d["units"], d.get("summary"))

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, self.index(name)]

    @property
    def warnings(self) -> list[dict]:
        """Plausibility warnings (kind, numbers, message)."""
        return self.summary.get("warnings", [])

    def to_pandas(self):
        """A DataFrame indexed by ``t [s]``, one column per channel;
        ``df.attrs["units"]`` maps channel to unit."""
        pd = _pandas()
        df = pd.DataFrame(self.values, index=pd.Index(self.time, name="t [s]"), columns=self.channels)
        df.attrs["units"] = dict(zip(self.channels, self.units))
        return df

    def to_xarray(self):
        """A DataArray over ``time`` (s) and ``channel``, with a ``unit``
        coordinate per channel."""
        xr = _xarray()
        return xr.DataArray(
            self.values,
            dims=("time", "channel"),
            coords={"time": self.time, "channel": self.channels, "unit": ("channel", self.units)},
            attrs={"time_unit": "s"},
        )

    def __repr__(self) -> str:
        return f"TimeHistory({len(self.time)} times x {len(self.channels)} channels)"


class Statistics(_Channels):
    """Mean and variance histories over random roughness.

    Attributes:
        method: ``montecarlo``, ``pem``, ``lyapunov``, ``modal`` or ``spectral``.
        time: s, ``(n_time,)``.
        mean: ``(n_time, n_channel)``, channel unit.
        variance: ``(n_time, n_channel)``, channel unit²; ``inf`` where white
            noise reaches a channel.
        mean_ci99: Monte Carlo only: half-width of the 99 % interval of the
            mean, channel unit; None otherwise.
        realisations: Monte Carlo only: the ensemble size.
        between: Lyapunov with ``between``: the covariance between two times.
        summary: ``stats.json`` of ``trackdyn stats``.
    """

    def __init__(self, d: dict):
        self.method: str = d["method"]
        self.time = d["time"]
        self.mean = d["mean"]
        self.variance = d["variance"]
        self.mean_ci99 = d.get("mean_ci99")
        self.realisations: int | None = d.get("realisations")
        self.between: dict | None = d.get("between")
        self.channels = list(d["channels"])
        self.units = list(d["units"])
        self.summary: dict = d["summary"]
        self.label: str | None = d.get("label")

    @property
    def std(self) -> np.ndarray:
        """Standard deviations (channel unit)."""
        with np.errstate(invalid="ignore"):
            return np.sqrt(np.maximum(self.variance, 0.0))

    def to_pandas(self):
        """A DataFrame indexed by ``t [s]`` with columns ``CHANNEL.mean`` and
        ``CHANNEL.std`` (and ``CHANNEL.mean_ci99`` for Monte Carlo)."""
        pd = _pandas()
        cols, names, units = [], [], {}
        sd = self.std
        for c, (name, unit) in enumerate(zip(self.channels, self.units)):
            cols += [self.mean[:, c], sd[:, c]]
            names += [f"{name}.mean", f"{name}.std"]
            units[f"{name}.mean"] = units[f"{name}.std"] = unit
            if self.mean_ci99 is not None:
                cols.append(self.mean_ci99[:, c])
                names.append(f"{name}.mean_ci99")
                units[f"{name}.mean_ci99"] = unit
        df = pd.DataFrame(np.column_stack(cols), index=pd.Index(self.time, name="t [s]"), columns=names)
        df.attrs["units"] = units
        return df

    def to_xarray(self):
        """A Dataset of ``mean`` and ``variance`` over ``time`` and ``channel``."""
        xr = _xarray()
        coords = {"time": self.time, "channel": self.channels, "unit": ("channel", self.units)}
        data = {"mean": (("time", "channel"), self.mean), "variance": (("time", "channel"), self.variance)}
        if self.mean_ci99 is not None:
            data["mean_ci99"] = (("time", "channel"), self.mean_ci99)
        return xr.Dataset(data, coords=coords, attrs={"method": self.method})

    def __repr__(self) -> str:
        n = f", {self.realisations} realisations" if self.realisations else ""
        return f"Statistics({self.method}{n}: {len(self.time)} times x {len(self.channels)} channels)"


class FrequencyResponse(_Channels):
    """Frequency response of every channel to a profile.

    Attributes:
        frequencies_hz: ``(n_freq,)``, Hz, log-spaced.
        response: complex ``(n_freq, n_channel)``, channel unit per m of profile
            (the layout of ``frf.npy``).
        units: the channel units (the response's unit is ``unit/m``).
        summary: the input, speed and warnings.
    """

    def __init__(self, d: dict):
        self.frequencies_hz = d["frequencies_hz"]
        self.response = d["response"]
        self.channels = list(d["channels"])
        self.units = list(d["units"])
        self.summary: dict = d["summary"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.response[:, self.index(name)]

    def to_pandas(self):
        """A DataFrame of the complex responses indexed by ``f [Hz]``."""
        pd = _pandas()
        df = pd.DataFrame(self.response, index=pd.Index(self.frequencies_hz, name="f [Hz]"), columns=self.channels)
        df.attrs["units"] = {c: f"{u}/m" for c, u in zip(self.channels, self.units)}
        return df

    def to_xarray(self):
        xr = _xarray()
        return xr.DataArray(
            self.response,
            dims=("frequency", "channel"),
            coords={"frequency": self.frequencies_hz, "channel": self.channels,
                    "unit": ("channel", [f"{u}/m" for u in self.units])},
            attrs={"frequency_unit": "Hz"},
        )

    def __repr__(self) -> str:
        return f"FrequencyResponse({len(self.frequencies_hz)} frequencies x {len(self.channels)} channels)"


class SpectralResponse(_Channels):
    """Stationary random response at constant speed.

    Attributes:
        omega_rad_s: ``(n_freq,)``, rad/s.
        psd: ``(n_freq, n_channel)``, one-sided in angular frequency,
            unit² per rad/s (the columns of ``psd.csv``).
        covariance: ``(n_channel, n_channel)``, unit·unit.
        summary: ``spectral.json`` (per channel σ, dynamic coefficient,
            Rice's crossing rate; the bands integrated).
    """

    def __init__(self, d: dict):
        self.omega_rad_s = d["omega_rad_s"]
        self.psd = d["psd"]
        self.covariance = d["covariance"]
        self.channels = list(d["channels"])
        self.units = list(d["units"])
        self.summary: dict = d["summary"]

    @property
    def frequencies_hz(self) -> np.ndarray:
        """``omega_rad_s / 2π`` (Hz)."""
        return self.omega_rad_s / (2 * np.pi)

    @property
    def std(self) -> np.ndarray:
        """Standard deviation per channel (channel unit)."""
        return np.sqrt(np.maximum(np.diag(self.covariance), 0.0))

    def to_pandas(self):
        pd = _pandas()
        df = pd.DataFrame(self.psd, index=pd.Index(self.omega_rad_s, name="omega [rad/s]"), columns=self.channels)
        df.attrs["units"] = {c: f"({u})^2/(rad/s)" for c, u in zip(self.channels, self.units)}
        return df

    def __repr__(self) -> str:
        return f"SpectralResponse({len(self.omega_rad_s)} frequencies x {len(self.channels)} channels)"


class LoadStudy(_Channels):
    """Non-linear and linearised runs side by side.

    Attributes:
        nonlinear, linearised: :class:`TimeHistory` of each run.
        distributions: per channel a dict of arrays ``level``,
            ``non_exceedance``, ``gaussian_non_exceedance``, ``centre``,
            ``density``, ``gaussian_density`` (the columns of
            ``NAME.distribution.csv``).
        summary: ``loads.json``.
    """

    def __init__(self, d: dict):
        self.channels = list(d["channels"])
        self.units = list(d["units"])
        self.nonlinear = TimeHistory(d["time"], d["nonlinear"], self.channels, self.units)
        self.linearised = TimeHistory(d["time"], d["linearised"], self.channels, self.units)
        self.distributions: dict[str, dict[str, np.ndarray]] = d["distributions"]
        self.summary: dict = d["summary"]

    def __repr__(self) -> str:
        return f"LoadStudy({len(self.nonlinear.time)} times x {len(self.channels)} channels)"


class Modes:
    """Modes about static equilibrium.

    Attributes:
        frequency_hz, omega_rad_s: undamped natural frequencies ``(n,)``.
        shapes: ``(n_coordinate, n_mode)``, mass-normalised.
        coordinates, coordinate_units: the free coordinates.
        eigenvalues: complex eigenvalues of the state matrix (1/s).
        summary: what ``trackdyn modes --json`` prints (damped modes with
            ``natural_frequency_hz``, ``damping_ratio``, ``kind``).
    """

    def __init__(self, d: dict):
        self.frequency_hz = d["frequency_hz"]
        self.omega_rad_s = d["omega_rad_s"]
        self.shapes = d["shapes"]
        self.coordinates = list(d["coordinates"])
        self.coordinate_units = list(d["coordinate_units"])
        self.eigenvalues = d["eigenvalues"]
        self.summary: dict = d["summary"]

    @property
    def damped(self) -> list[dict]:
        return self.summary["damped"]

    def __repr__(self) -> str:
        return f"Modes({len(self.frequency_hz)} undamped, {len(self.damped)} damped)"


# What each matrix is, as index.json says.
_MEANING = {
    "M": "mass matrix, n x n [kg, kg m^2]",
    "C": "damping matrix, n x n [N s/m, N m s/rad]",
    "K": "stiffness matrix, n x n [N/m, N m/rad]",
    "Ks": "force per internal state, n x ns",
    "B0": "force per unit profile height under each wheel, n x nw [N/m]",
    "B1": "force per unit profile rate, n x nw [N s/m]",
    "B2": "force per unit profile acceleration, n x nw [N s^2/m]",
    "A": "state matrix for x = [q, qdot, s], (2n+ns) x (2n+ns) [1/s]",
    "B": "state input matrix for u = [w, wdot, wddot], (2n+ns) x 3nw",
    "Cy": "output matrix, channels x states",
    "Dy": "feed-through, channels x inputs",
    "F_v2": "generalised force per unit (v_c^2 - v_op^2), n x 1",
    "B_v2": "state rate per unit (v_c^2 - v_op^2), (2n+ns) x 1",
    "Dy_v2": "output feed-through per unit (v_c^2 - v_op^2), channels x 1",
    "B_ac": "state rate per unit (a_c - a_op), (2n+ns) x 1",
    "Dy_ac": "output feed-through per unit (a_c - a_op), channels x 1",
    "y0": "channel values at the operating point",
    "q0": "static equilibrium coordinates [m, rad]",
}


class Matrices:
    """The linearised model: ``m["K"]`` etc. by the names of
    ``trackdyn matrices``' files (``M C K Ks B0 B1 B2 A B Cy Dy F_v2 B_v2
    Dy_v2 B_ac Dy_ac y0 q0``), with their index.

    Attributes:
        arrays: name → float64 array.
        coordinates: rows/columns of ``M, C, K`` (dicts with name, unit).
        inputs: the wheels' profile inputs (columns of ``B0, B1, B2``).
        channels: rows of ``Cy, Dy``.
        internal_states: elements with an internal state (columns of ``Ks``).
        meaning: name → what the matrix is.
        summary: ``index.json`` (equations, operating point, the above).
    """

    def __init__(self, d: dict):
        self.arrays: dict[str, np.ndarray] = d["arrays"]
        self.summary: dict = d["summary"]
        self.coordinates = self.summary["coordinates"]
        self.inputs = self.summary["inputs"]
        self.channels = self.summary["channels"]
        self.internal_states = self.summary["internal_states"]
        self.meaning = dict(_MEANING)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def keys(self):
        return self.arrays.keys()

    def __repr__(self) -> str:
        return f"Matrices({len(self.coordinates)} coordinates, {len(self.inputs)} inputs, {len(self.channels)} channels)"


class Comparison:
    """Several scenarios side by side: ``runs`` (one :class:`TimeHistory`
    or :class:`Statistics` each, with ``label``) and ``channels``, the
    channels compared."""

    def __init__(self, d: dict, stats: bool):
        self.channels: list[str] = list(d["compared"])
        self.runs: list[Any] = []
        for r in d["runs"]:
            one = Statistics(r) if stats else TimeHistory._of(r)
            one.label = r["label"]
            self.runs.append(one)

    def __getitem__(self, label: str):
        for r in self.runs:
            if r.label == label:
                return r
        raise KeyError(label)

    def __repr__(self) -> str:
        return f"Comparison({[r.label for r in self.runs]}, {len(self.channels)} channels)"


class SweepResult:
    """The results table of a sweep: one row per point (``point``,
    ``status``, ``error``, ``warnings``, the parameters, the derived keys,
    then the metrics), as ``table.csv``.

    Attributes:
        columns, units, kinds (``float``, ``int``, ``text``, ``bool``),
        descriptions: per column.
        rows: per point, the cells (None where missing).
        summary: what ``sweep.json`` records (parameters, design, counts of
            ok, flagged and failed points).
    """

    def __init__(self, d: dict):
        cols = d["columns"]
        self.columns = [c[0] for c in cols]
        self.units = [c[1] for c in cols]
        self.kinds = [c[2] for c in cols]
        self.descriptions = [c[3] for c in cols]
        self.rows: list[list[Any]] = d["rows"]
        self.summary: dict = d["summary"]

    def column(self, name: str) -> np.ndarray:
        """One column: float64 with NaN for missing numbers, else objects."""
        j = self.columns.index(name)
        vals = [r[j] for r in self.rows]
        if self.kinds[j] in ("float", "int"):
            return np.array([np.nan if v is None else v for v in vals], dtype=float)
        return np.array(vals, dtype=object)

    @property
    def failed(self) -> list[tuple[int, str]]:
        """``(point, error)`` of every failed point."""
        j, e = self.columns.index("status"), self.columns.index("error")
        p = self.columns.index("point")
        return [(r[p], r[e]) for r in self.rows if r[j] == "failed"]

    def to_pandas(self):
        """A DataFrame with the table's columns; ``df.attrs["units"]`` and
        ``df.attrs["descriptions"]`` per column."""
        pd = _pandas()
        df = pd.DataFrame(self.rows, columns=self.columns)
        df.attrs["units"] = dict(zip(self.columns, self.units))
        df.attrs["descriptions"] = dict(zip(self.columns, self.descriptions))
        return df

    def __repr__(self) -> str:
        p = self.summary.get("points", {})
        return f"SweepResult({len(self.rows)} points, {p.get('failed', 0)} failed, {len(self.columns)} columns)"
