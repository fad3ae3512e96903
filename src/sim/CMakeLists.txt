# eostab::sim: the scenario (read, overridden, written), the plant, sensors,
# base motion, references and the simulator over the controller core.
eostab_add_library(sim PUBLIC eostab_core eostab_io eostab_signal)
# The batch engine's vector tanh, cbrt and pow (src/sim/batch_isa.cpp): glibc's
# libmvec, part of libc6-dev (docs/batch.md).
target_link_libraries(eostab_sim PRIVATE mvec)
# Its loop (batch_isa.cpp): no fused multiply-add (AVX-512F brings FMA, and
# GCC contracts a*b+c by default), so each lane rounds as the scalar engine
# does; -Wno-psabi: see the file's head.
set_source_files_properties(batch_isa.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-Wno-psabi"
                                                     SKIP_UNITY_BUILD_INCLUSION ON)
# The batch engine's other files outside the library's unity batches
# (EOSTAB_UNITY_BUILD_LIBRARY): the batches of the files before them stay as they were.
set_source_files_properties(batch.cpp run_failure.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
