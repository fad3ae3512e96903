# eostab::analysis: metrics of a trace, runs of a scenario, sweeps and robustness.
eostab_add_library(analysis PUBLIC eostab_sim PRIVATE Threads::Threads)
# The batch engine's sweep blocks (issue 26) outside the unity batches: the others stay as they were.
set_source_files_properties(sweep_batch.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
