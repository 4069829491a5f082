"""Prints a study store's complete trials as `COUNT HASH`: a SHA-256 over every complete trial's
identity and bits (job key, index, phase, times, metrics, each signal's bytes, each event), the job
key with an optional PREFIX removed and only jobs under it counted. With --duplicates it prints
`COUNT DUPLICATES HASH`, DUPLICATES the (session, index) pairs stored more than once.

Usage: store_digest.py DB [PREFIX] [--duplicates]
"""
import hashlib
import sqlite3
import sys

args = [a for a in sys.argv[1:] if a != "--duplicates"]
con = sqlite3.connect(args[0])
prefix = args[1] if len(args) > 1 else ""
rows = con.execute("""select s.job_key, t.idx, t.phase, t.t_start, t.t_end, t.metrics_json, t.id
                      from trials t join sessions s on s.id = t.session_id
                      where t.status = 'complete' and s.job_key like ? || '%' order by 1, 2""", (prefix,)).fetchall()
h = hashlib.sha256()
for job, idx, phase, t0, t1, metrics, tid in rows:
    h.update(repr((job[len(prefix):], idx, phase, t0.hex(), t1.hex(), metrics)).encode())
    for ch, data in con.execute("select channel, data from signals where trial_id = ? order by channel", (tid,)):
        h.update(ch.encode())
        h.update(data)
    for ev in con.execute("select t, from_state, to_state, cause, joint, value from events where trial_id = ? order by id",
                          (tid,)):
        h.update(repr(ev).encode())
if "--duplicates" in sys.argv[1:]:
    dup = con.execute("select count(*) from (select session_id, idx from trials group by 1, 2 having count(*) > 1)").fetchone()[0]
    print(len(rows), dup, h.hexdigest())
else:
    print(len(rows), h.hexdigest())
