"""The learner and sessions from Python (learner.hpp, session.hpp): ask, tell, durable trials,
the same session file as the command line's, pools cached safely, and the stores."""

import json

import numpy as np
import pytest

import smoothbeta as sb


def outcome(x):
    return 1.0 if x[0] > 0.2 else 0.0


def test_learner_loop_learns_and_keeps_every_trial():
    rng = np.random.default_rng(2)
    pool = sb.Pool(rng.uniform(-1, 1, size=(300, 2)))
    store = sb.MemoryTrialStore(2)
    learner = sb.ActiveLearner(sb.SmoothedBeta([4.0, 4.0]), "ei",
                               sb.LearnerOptions(relearn_every=5, seed=3), store)
    for _ in range(15):
        (c,) = learner.ask(pool)
        ok = outcome(pool.rows[c.index])
        result = learner.tell(c.trial, ok, 1 - ok)
        assert result.status == sb.RecordStatus.RECORDED
    assert store.told_count() == 15 == learner.model.size
    assert learner.searched_at == 15 and learner.last_search is not None
    # The same outcome again is a no-op; another is an error that changes nothing.
    assert learner.tell(c.trial, ok, 1 - ok).status == sb.RecordStatus.ALREADY_RECORDED
    with pytest.raises(ValueError):
        learner.tell(c.trial, 1 - ok, ok)
    # A learner on the same store rebuilds the same model.
    again = sb.ActiveLearner(sb.SmoothedBeta([4.0, 4.0]), "ei", sb.LearnerOptions(seed=3),
                             store)
    np.testing.assert_array_equal(again.model.precision, learner.model.precision)
    np.testing.assert_array_equal(again.model.trials, learner.model.trials)


def test_arrays_asked_about_are_not_taken_for_one_another():
    # An array is copied, asked and forgotten: a later array at the same address (the copy's
    # memory freed and reused) is never mistaken for the cached one.
    learner = sb.ActiveLearner(sb.SmoothedBeta([10.0]), "mean")
    learner.tell([0.0], 1, 0)
    for centre in (0.0, 5.0, 0.0):
        pool = np.array([[centre - 0.1], [centre + 3.0]])
        (c,) = learner.ask(pool)
        learner.tell(c.trial, 0, 1)
        best = int(np.argmax(learner.model.posterior(pool).mean()))
        assert c.index in (0, 1) and best in (0, 1)


def test_session_file_is_shared_with_the_cli(cli, tmp_path):
    db = tmp_path / "s.db"
    rng = np.random.default_rng(6)
    pool = sb.Pool(rng.uniform(-1, 1, size=(100, 2)))
    with sb.Session.create(str(db), ["a", "b"], relearn_every=4, seed=5) as s:
        for _ in range(6):
            (c,) = s.ask(pool)
            ok = outcome(pool.rows[c.index])
            s.tell(c.trial, ok, 1 - ok)
        s.tell([0.9, 0.9], 1, 0, where='{"by":"hand"}')
        status = s.status()
        model = s.model
    assert s.closed
    with pytest.raises(ValueError, match="closed"):
        s.status()
    assert status.trials == 7 and status.features == ["a", "b"] and status.learned
    from_cli = json.loads(cli("session", "status", "--db", db).stdout)
    assert from_cli["trials"] == 7
    np.testing.assert_array_equal(from_cli["precision"], status.precision)
    cli("session", "tell", "--db", db, "--features", "0.5,-0.5", "--failure")
    reopened = sb.Session.open(str(db), read_only=True)
    assert reopened.status().trials == 8
    np.testing.assert_array_equal(reopened.model.trials[:7], model.trials)
    reopened.export_trials(str(tmp_path / "t.csv"))
    assert (tmp_path / "t.csv").read_text().splitlines()[0] == "a,b,successes,failures"
    with pytest.raises(sb.FileError, match="read-only|read only"):
        reopened.tell([0.0, 0.0], 1, 0)
    with pytest.raises(sb.FileError, match="exists"):
        sb.Session.create(str(db), ["a", "b"])


def test_sqlite_store_survives_reopening(tmp_path):
    path = str(tmp_path / "t.db")
    store = sb.SqliteTrialStore.create(path, 2)
    (r,) = store.reserve([sb.Reservation([0.1, 0.2], '{"i":1}', 0.5)], 60.0)
    assert [p.id for p in store.pending()] == [r.id]
    store.record(r.id, 1, 0)
    store.append(sb.Trial([0.3, 0.4], 0, 1))
    store.set_setting("k", "v")
    del store
    back = sb.SqliteTrialStore.open(path, read_only=True)
    told = back.told()
    assert [t.successes for t in told] == [1, 0] and back.setting("k") == "v"
    np.testing.assert_array_equal(told[0].x, [0.1, 0.2])
