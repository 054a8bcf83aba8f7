#!/usr/bin/python3
"""Renders a list of pieces on Dask workers: `guitarist batch` one item per task, into one folder.

    scripts/batch_dask.py LIST -o DIR (--local N | --scheduler ADDRESS) [-- render options]

Each task runs `guitarist batch LIST -o DIR --shard I/COUNT` on a worker, so item I is named and
written exactly as a serial `guitarist batch LIST -o DIR` would (the same bytes: the outputs hold
no times or host names). LIST, DIR and the inputs must be at the same paths on every worker (a
shared folder). A task whose worker dies is run again on another (Dask reschedules it; its
guitarist dies with the worker), one that raises is retried (--retries); items done already are
skipped by guitarist itself, so a rerun redoes only what is missing. Ends with a summary: items
done/failed/skipped, hours of audio rendered, and x real time per worker core.

Dask comes from Debian (python3-distributed, scripts/install-deps.sh), nothing from pip.
"""
import argparse
import ctypes
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def list_items(path):
    """The items of LIST as guitarist counts them: lines that are not blank and not # comments."""
    with open(path, encoding="utf-8", errors="replace") as f:
        return [line.strip() for line in f if line.strip() and not line.strip().startswith("#")]


def _die_with_parent():
    # The guitarist child is killed when the worker that started it dies, so a rescheduled item
    # never has two renders at once.
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


class RenderCrashed(RuntimeError):
    """guitarist ended by a signal or with a usage error: worth a retry (Dask's retries=)."""


def render_item(guitarist, list_path, out_dir, index, count, options):
    """One task: item `index` of the list. Returns what guitarist said about it and what it cost."""
    cmd = [guitarist, "batch", list_path, "-o", out_dir, "--shard", f"{index}/{count}", *options]
    start = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=_die_with_parent)
    streams = {}
    readers = [threading.Thread(target=lambda k=k, f=f: streams.__setitem__(k, f.read()))
               for k, f in (("out", proc.stdout), ("err", proc.stderr))]
    for t in readers:
        t.start()
    _, status, usage = os.wait4(proc.pid, 0)  # the child's own CPU time, whatever else the worker runs
    proc.returncode = os.waitstatus_to_exitcode(status)
    for t in readers:
        t.join()
    out, err = streams["out"], streams["err"]
    wall = time.monotonic() - start
    cpu = usage.ru_utime + usage.ru_stime
    lines = [line.split("\t") for line in out.decode(errors="replace").splitlines() if line.count("\t") == 2]
    if proc.returncode not in (0, 1) or not lines:  # 1 = the item failed (recorded in DIR/failures.csv)
        raise RenderCrashed(f"{' '.join(cmd)}: status {proc.returncode}: {err.decode(errors='replace')[-400:]}")
    outcome, name, audio_s = lines[0]
    error = ""
    if outcome == "failed":
        tail = [l for l in err.decode(errors="replace").splitlines() if ": failed: " in l]
        error = tail[-1].split(": failed: ", 1)[1] if tail else ""
    return {"index": index, "name": name, "outcome": outcome, "audio_s": float(audio_s), "wall_s": wall, "cpu_s": cpu,
            "host": socket.gethostname(), "error": error}


def run_items(client, guitarist, list_path, out_dir, options, retries=3, progress=None):
    """Submits every item and gathers the results in completion order; `progress(result, done, count)`
    is called after each. Returns the results in list order."""
    count = len(list_items(list_path))
    futures = [client.submit(render_item, guitarist, list_path, out_dir, i, count, list(options), retries=retries,
                             pure=False, key=f"guitarist-item-{i}") for i in range(count)]
    from distributed import as_completed
    results = [None] * count
    finished = 0
    for future in as_completed(futures):
        finished += 1
        try:
            r = future.result()
        except Exception as e:  # retries spent (or a worker killed too often): the item is a failure
            i = futures.index(future)
            r = {"index": i, "name": f"item {i}", "outcome": "failed", "audio_s": 0.0, "wall_s": 0.0, "cpu_s": 0.0,
                 "host": "", "error": str(e).splitlines()[0] if str(e) else type(e).__name__}
        results[r["index"]] = r
        if progress:
            progress(r, finished, count)
    return results


def summary(results, elapsed_s, cores):
    done = [r for r in results if r["outcome"] == "done"]
    skipped = [r for r in results if r["outcome"] == "skipped"]
    failed = [r for r in results if r["outcome"] == "failed"]
    audio = sum(r["audio_s"] for r in done)
    busy = sum(r["wall_s"] for r in done)
    cpu = sum(r["cpu_s"] for r in done)
    lines = [f"batch_dask: {len(results)} items: {len(done)} done, {len(failed)} failed, {len(skipped)} skipped",
             f"batch_dask: {audio / 3600:.3f} h of audio rendered ({audio:.1f} s) in {elapsed_s:.1f} s on {cores} worker cores"]
    if busy > 0:
        lines.append(f"batch_dask: {audio / busy:.1f}x real time per worker core (audio / the tasks' wall time; "
                     f"{audio / cpu:.1f}x per CPU second), {audio / elapsed_s:.1f}x real time overall")
    for r in failed:
        lines.append(f"batch_dask: failed: {r['name']}: {r['error']}")
    return "\n".join(lines)


def default_guitarist():
    built = os.path.join(HERE, "..", "build", "src", "app", "guitarist")
    return os.path.abspath(built) if os.path.exists(built) else (shutil.which("guitarist") or built)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    options = []
    if "--" in argv:
        cut = argv.index("--")
        argv, options = argv[:cut], argv[cut + 1:]
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 epilog="Options after -- go to `guitarist batch` (e.g. -- --rehearse 3 --bvh).")
    ap.add_argument("list", help="text file: one input per line (as guitarist batch reads it)")
    ap.add_argument("-o", "--output-dir", required=True, help="dataset folder, shared by every worker")
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--local", type=int, metavar="N", help="a LocalCluster of N single-threaded worker processes")
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running scheduler, e.g. tcp://10.0.0.1:8786")
    ap.add_argument("--guitarist", default=default_guitarist(), help="the program, at the same path on every worker")
    ap.add_argument("--retries", type=int, default=3, help="times a task that raised is run again (default 3)")
    a = ap.parse_args(argv)
    list_path, out_dir = os.path.abspath(a.list), os.path.abspath(a.output_dir)
    if not os.path.isfile(list_path):
        ap.error(f"{a.list}: no such list")
    if a.local is not None and a.local < 1:
        ap.error("--local: at least 1 worker")
    os.makedirs(out_dir, exist_ok=True)

    try:
        from distributed import Client, LocalCluster
    except ImportError:
        sys.exit(f"batch_dask: {sys.executable} has no Dask distributed: install Debian's python3-distributed "
                 "(scripts/install-deps.sh) and run the script with /usr/bin/python3")
    cluster = LocalCluster(n_workers=a.local, threads_per_worker=1, processes=True, dashboard_address=None) if a.local else None
    client = Client(cluster if cluster else a.scheduler)
    cores = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
    count = len(list_items(list_path))
    print(f"batch_dask: {count} items on {cores} worker cores ({client.scheduler.address})", file=sys.stderr)

    def show(r, finished, total):
        extra = f" ({r['error']})" if r["error"] else f" {r['audio_s']:.1f} s of audio in {r['wall_s']:.1f} s on {r['host']}"
        print(f"[{finished}/{total}] {r['name']}: {r['outcome']}{extra}", file=sys.stderr, flush=True)

    start = time.monotonic()
    try:
        results = run_items(client, a.guitarist, list_path, out_dir, options, a.retries, show)
    finally:
        client.close()
        if cluster:
            cluster.close()
    print(summary(results, time.monotonic() - start, cores), file=sys.stderr)
    failed = sum(r["outcome"] == "failed" for r in results)
    return 1 if results and failed == len(results) else 0  # as guitarist batch: only when every item failed


if __name__ == "__main__":
    sys.exit(main())
