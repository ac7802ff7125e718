"""Running the cores: the workers where transport meets the actor and learner cores (`workers`), the run folder,
the debug (one process) and distributed runtimes and the local launcher (`runs`), `selfnav reproduce`
(`reproduce`), and the benchmarks (`bench`, `bench_system`)."""
