"""The Dask cluster a sweep's rows run on: a local one (every socket on 127.0.0.1) or a running
scheduler, with where its dashboard is, if anywhere."""
import os


def _dashboard_available():
    import importlib.util
    return importlib.util.find_spec("bokeh") is not None


def start_cluster(scheduler=None, workers=None, threads_per_job=1, echo=print):
    """(client, cluster, dashboard message). cluster is None for an external scheduler."""
    import dask
    from distributed import Client, LocalCluster
    if scheduler:
        client = Client(scheduler, timeout="30s")
        cluster = None
        services = client.scheduler_info().get("services", {})
        dashboard_msg = (f"Dask dashboard: {client.dashboard_link}" if "dashboard" in services
                         else "Dask dashboard: not served by this scheduler")
    else:
        workers = workers or max(1, (os.cpu_count() or 1) // threads_per_job)
        # A worker that dies mid-row fails its task at once (KilledWorker) so that --retries, not
        # Dask's silent rescheduling (3 by default), decides and the progress shows the retry.
        with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
            # Every socket on 127.0.0.1, the scheduler's HTTP server included: it is started even
            # without bokeh, and dashboard_address=None would put it on 0.0.0.0:8787.
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address="127.0.0.1:0", worker_dashboard_address="127.0.0.1:0",
                                   memory_limit=0, silence_logs=40)  # logging.ERROR: we report dead workers
            client = Client(cluster)
        dashboard_msg = (f"Dask dashboard: {client.dashboard_link}" if _dashboard_available() else
                         "Dask dashboard: unavailable (it needs bokeh, which is not installed; "
                         "Debian bookworm does not package it)")
    return client, cluster, dashboard_msg
