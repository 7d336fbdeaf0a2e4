find_package(GTest REQUIRED)
# ctest runs two tests at once on two cores: idle OpenMP threads sleep instead of spinning
set(TRIBODEM_TEST_ENV "OMP_NUM_THREADS=2;OMP_WAIT_POLICY=PASSIVE")
include(GoogleTest)

function(tribodem_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tribodem_core GTest::gtest GTest::gtest_main tribodem_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TRIBODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${TRIBODEM_TEST_ENV}")
endfunction()

tribodem_test(unit_tests unit/test_units.cpp unit/test_scenario.cpp unit/test_restitution.cpp unit/test_neighbor.cpp unit/test_placement.cpp
              unit/test_pair_batch.cpp unit/test_checkpoint_file.cpp unit/test_bspline.cpp unit/test_range_steal.cpp
              unit/test_prefetch_choice.cpp unit/test_contact_field.cpp unit/test_run_folder.cpp
              unit/test_contact_laws.cpp unit/test_products.cpp)
tribodem_test(physics_tests physics/test_collision.cpp physics/test_friction.cpp physics/test_vibration.cpp
              physics/test_conservation.cpp physics/test_determinism.cpp physics/test_charging.cpp physics/test_instability.cpp physics/test_field.cpp physics/test_mesh.cpp
              physics/test_field_refresh.cpp
              physics/test_electrodes.cpp physics/test_bed_file.cpp physics/test_settling.cpp physics/test_drag.cpp physics/test_flow.cpp)

# The whole program: outputs read back by a real VTK reader, and bad scenarios named by line.
find_program(DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
# The VTK readers: python3-vtk9's (in Debian's python3) or ParaView's pvpython, whichever is here
# (the two packages conflict); scripts/install-deps installs python3-vtk9 only when neither is.
execute_process(COMMAND ${DEBIAN_PYTHON} -c "import vtkmodules.vtkIOXML" RESULT_VARIABLE TRIBODEM_NO_VTK9
                OUTPUT_QUIET ERROR_QUIET)
find_program(PVPYTHON pvpython)
if(NOT TRIBODEM_NO_VTK9)
  set(VTK_PYTHON ${DEBIAN_PYTHON})
elseif(PVPYTHON)
  set(VTK_PYTHON ${PVPYTHON})
else()
  message(WARNING "no VTK for Python (python3-vtk9 or ParaView's pvpython): cli_outputs_and_vtk and field_grid_vti "
                  "will fail; scripts/install-deps installs python3-vtk9")
  set(VTK_PYTHON ${DEBIAN_PYTHON})
endif()
add_test(NAME cli_outputs_and_vtk
         COMMAND ${VTK_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_outputs.py $<TARGET_FILE:tribodem>
                 ${CMAKE_SOURCE_DIR}/examples/vibrated_bed/scenario.toml)
add_test(NAME cli_bad_scenarios
         COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_bad_scenarios.py $<TARGET_FILE:tribodem>
                 ${CMAKE_CURRENT_SOURCE_DIR}/reference/bad_scenarios)
add_test(NAME paper_case_shortened
         COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_pa_pc.py $<TARGET_FILE:tribodem>
                 ${CMAKE_SOURCE_DIR}/examples/pa_pc_vibrated_bed/scenario.toml ${CMAKE_SOURCE_DIR}/scripts/plot_run.py)
add_test(NAME checkpoint_restart
         COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_restart.py $<TARGET_FILE:tribodem>
                 ${CMAKE_SOURCE_DIR}/examples/pa_pc_vibrated_bed/scenario.toml)
add_test(NAME separator_files_and_plots
         COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_separator.py $<TARGET_FILE:tribodem>
                 ${CMAKE_SOURCE_DIR}/scripts/plot_run.py)
add_test(NAME plots_and_summary
         COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_plots.py ${CMAKE_SOURCE_DIR}/scripts/plot_run.py)
add_test(NAME run_folder_and_messages
         COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_run_folder.py $<TARGET_FILE:tribodem>
                 ${CMAKE_SOURCE_DIR}/examples/pa_pc_vibrated_bed/scenario.toml)
add_test(NAME field_grid_vti
         COMMAND ${VTK_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_field_grid.py $<TARGET_FILE:tribodem>
                 ${CMAKE_SOURCE_DIR}/examples/pa_pc_vibrated_bed/with_electrodes.toml)

# Domain decomposition: the same files on 1, 2 and 3 ranks, restarts across rank counts.
if(TRIBODEM_MPI)
  add_test(NAME mpi_ranks_agree
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_mpi.py $<TARGET_FILE:tribodem>
                   ${MPIEXEC_EXECUTABLE} ${CMAKE_SOURCE_DIR}/examples/pa_pc_vibrated_bed/scenario.toml
                   ${CMAKE_SOURCE_DIR}/examples/vibrated_bed/scenario.toml)
  set_tests_properties(mpi_ranks_agree PROPERTIES ENVIRONMENT "${TRIBODEM_TEST_ENV}")
endif()

set_tests_properties(cli_outputs_and_vtk cli_bad_scenarios paper_case_shortened checkpoint_restart field_grid_vti
                     run_folder_and_messages plots_and_summary separator_files_and_plots
                     PROPERTIES ENVIRONMENT "${TRIBODEM_TEST_ENV}")

# The Python module (python/): its pytest tests, against this build's module and command line.
if(TRIBODEM_PYTHON)
  add_test(NAME python_module
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES ENVIRONMENT
                       "${TRIBODEM_TEST_ENV};TRIBODEM_PYTHONPATH=${CMAKE_BINARY_DIR}/python;TRIBODEM_EXE=$<TARGET_FILE:tribodem>")
endif()
