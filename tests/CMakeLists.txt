set(SRATRL_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "the read-only shared folder (reference data)")
sratrl_add_test(sim_unit_test SOURCES unit/sim/idm_test.cc unit/sim/bicycle_test.cc unit/sim/mobil_test.cc
                unit/core/rng_test.cc LIBS sratrl::env)
