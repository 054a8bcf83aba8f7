#!/usr/bin/python3
"""scripts/batch_dask.py on a LocalCluster of two workers, one of them killed mid-run: every item still
completes, with the same bytes as a serial `guitarist batch` of the list; a broken input lands in
failures.csv; a second run skips everything.

    test_batch_dask.py GUITARIST SOURCE_DIR SHARED_DATA_DIR SCRATCH_DIR

Exits 77 (CTest's skip) with a message when python3-distributed or the ClassTab MIDI files are missing.
"""
import filecmp
import os
import shutil
import signal
import sys
import time

SKIP = 77


def tree(d):
    files = {}
    for root, _, names in os.walk(d):
        for n in names:
            if n != ".failures.lock":
                p = os.path.join(root, n)
                with open(p, "rb") as f:
                    files[os.path.relpath(p, d)] = f.read()
    return files


def main():
    guitarist, source_dir, shared, scratch = sys.argv[1:5]
    try:
        import distributed  # noqa: F401
    except ImportError:
        print("python3-distributed is not installed (scripts/install-deps.sh); skipping")
        return SKIP
    midi_dir = os.path.join(shared, "classtab-midi")
    if not os.path.isdir(midi_dir):
        print(f"shared data folder 'classtab-midi' not found under {shared}; skipping")
        return SKIP
    sys.path.insert(0, os.path.join(source_dir, "scripts"))
    import batch_dask
    from distributed import Client, LocalCluster

    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    files = sorted(f for f in os.listdir(midi_dir) if f.endswith(".mid"))[:12]
    with open(os.path.join(scratch, "broken.mid"), "w") as f:
        f.write("not a MIDI file")
    list_path = os.path.join(scratch, "list.txt")
    with open(list_path, "w") as f:
        f.write("".join(os.path.join(midi_dir, m) + "\n" for m in files) + "broken.mid\n")
    options = ["--rehearse", "1"]
    serial, parallel = os.path.join(scratch, "serial"), os.path.join(scratch, "dask")
    rc = os.spawnv(os.P_WAIT, guitarist, [guitarist, "batch", list_path, "-o", serial, *options])
    assert rc == 0, f"serial batch: status {rc}"

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        pids = client.run(os.getpid)
        killed = []

        def kill_one(result, finished, count):
            # After the first item, both workers are busy with the next ones: kill one of them.
            if not killed:
                victim = sorted(pids.items())[0]
                os.kill(victim[1], signal.SIGKILL)
                killed.append(victim)

        results = batch_dask.run_items(client, guitarist, list_path, parallel, options, progress=kill_one)
        deadline = time.monotonic() + 60  # the nanny starts a fresh worker in its place
        while len(client.scheduler_info()["workers"]) < 2 and time.monotonic() < deadline:
            time.sleep(0.2)
        assert killed and killed[0][1] not in client.run(os.getpid).values(), "no worker was killed"
        outcomes = [r["outcome"] for r in results]
        assert outcomes == ["done"] * len(files) + ["failed"], outcomes
        assert "not a Standard MIDI File" in results[-1]["error"], results[-1]
        print(batch_dask.summary(results, 1.0, 2))

        a, b = tree(serial), tree(parallel)
        assert sorted(a) == sorted(b), (sorted(set(a) ^ set(b)))
        differing = [k for k in a if a[k] != b[k]]
        assert not differing, f"files differ between the serial and the Dask run: {differing}"
        assert b"broken.mid," in b["failures.csv"], b["failures.csv"]
        assert len(a) == 5 * len(files) + 2, len(a)

        again = batch_dask.run_items(client, guitarist, list_path, parallel, options)
        assert [r["outcome"] for r in again] == ["skipped"] * len(files) + ["failed"], again
        assert tree(parallel) == b
    assert filecmp.cmp(os.path.join(serial, "failures.csv"), os.path.join(parallel, "failures.csv"), shallow=False)
    shutil.rmtree(scratch, ignore_errors=True)
    print(f"{len(files)} items: the Dask run with a worker killed gives the serial run's bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
