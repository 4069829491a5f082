"""armrehab.Study (a study store, read-only, as pandas DataFrames) and armrehab.run_study."""

from . import _armrehab


def _frame(columns):
    import pandas as pd
    return pd.DataFrame(columns)


class Study:
    """A study store (docs/data.md) opened read-only: nothing is written to the file.

    subjects(), sessions(), trials(), events(), claims() return pandas DataFrames with the
    columns of the store's tables; trials() has the trial table's columns (status as text) and
    one column per metric instead of metrics_json (NaN where a trial lacks the metric).
    signals(trial_id) returns {channel: numpy array} that own the samples read from the store.
    """

    def __init__(self, path):
        self._s = _armrehab._Study(str(path))

    @property
    def path(self):
        return self._s.path

    def meta(self, key):
        """The study-level value of key (e.g. 'study', 'metric_unit.rmse'), or None."""
        return self._s.meta(key)

    def subjects(self):
        return _frame(self._s.subjects())

    def sessions(self):
        return _frame(self._s.sessions())

    def trials(self):
        return _frame(self._s.trials())

    def events(self):
        """Safety events and controller notices of every trial, with their trial_id."""
        return _frame(self._s.events())

    def claims(self):
        """The claims the study checked: id, statement, source, value, holds."""
        return _frame(self._s.claims())

    def signals(self, trial_id):
        """{channel: samples} of one trial; sample i is at i / rate_hz s (signal_info)."""
        data, _ = self._s.signals(int(trial_id))
        return data

    def signal_info(self, trial_id):
        """channel, unit, rate_hz and n of one trial's signals, in the store's order."""
        import pandas as pd
        data, info = self._s.signals(int(trial_id))
        return pd.DataFrame([(c, u, r, len(data[c])) for c, u, r in info],
                            columns=["channel", "unit", "rate_hz", "n"])

    def __repr__(self):
        return f"armrehab.Study({self.path!r})"


def run_study(name, config=None, db=None, workers=0, subjects=0, repetitions=0,
              extensions=False, progress=True, hardware="sim", bus="sim", bus_effects="",
              trials_scale=1.0):
    """Runs the study `name` (interaction, aan, transparency, arm_support, force_field,
    workspace_load) as `armrehab study`: into db (default out/<study>.db), resuming what it holds,
    with progress on stderr. config is a study YAML path (None: the built-in one). repetitions is
    transparency's per target, extensions AAN's SJB_PJ and BLEND, trials_scale force_field's
    shortening of every phase, in (0, 1]. hardware, bus and bus_effects are the CLI's
    --hardware (sim, or canopen: CiA 402 drives over the simulated bus), --bus and --bus-effects
    (docs/canopen.md); a store is resumed only on the same hardware. Returns a dict: study, db,
    trials_total, trials_done, trials_skipped, interrupted, wall_s, errors, claims. The GIL is
    released while it runs; Ctrl-C stops it cleanly after the running trials (interrupted = True)."""
    return _armrehab._run_study(name, "" if config is None else str(config),
                                "" if db is None else str(db), int(workers), int(subjects),
                                int(repetitions), bool(extensions), bool(progress), str(hardware),
                                str(bus), str(bus_effects), float(trials_scale))
