# Command-line contract checks: exit codes and one-line messages of `earol`.
if(NOT TARGET earol_app)
  return()
endif()
set(_earol_cli_check ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.sh)
function(earol_cli_test name expected_code expected_text)
  add_test(NAME ${name} COMMAND bash ${_earol_cli_check} "${expected_code}" "${expected_text}" $<TARGET_FILE:earol_app> ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS apps WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/unknown_key.yaml "platform:\n  mass_kg: 1.9\n  wheel_base: 0.35\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/negative_mass.yaml "platform:\n  mass_kg: -2\n")
earol_cli_test(apps_help 0 "config" --help)
earol_cli_test(apps_version 0 "earol ${PROJECT_VERSION}" --version)
earol_cli_test(apps_config_check_ok 0 "ok" config check config/platform.yaml)
earol_cli_test(apps_config_unknown_key 2 "platform.wheel_base" config check ${CMAKE_CURRENT_BINARY_DIR}/unknown_key.yaml)
earol_cli_test(apps_config_negative_mass 2 "platform.mass_kg" config check ${CMAKE_CURRENT_BINARY_DIR}/negative_mass.yaml)
earol_cli_test(apps_config_missing_file 2 "cannot open" config check /nonexistent.yaml)
earol_cli_test(apps_unknown_subcommand 2 "" no-such-command)
# A short closed-loop flight (LIO in the loop) writes the outputs of the contract.
add_test(NAME apps_sim_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim_smoke.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/sim_smoke)
set_tests_properties(apps_sim_smoke PROPERTIES LABELS apps TIMEOUT 600)
# Failure injection mid-flight: LiDAR dropout (2 s) and IMU gap (0.3 s), events in summary.json.
add_test(NAME apps_sim_failures COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim_failures.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/sim_failures)
set_tests_properties(apps_sim_failures PROPERTIES LABELS apps TIMEOUT 300)
# `earol bench paper --quick` on one seed: the results.json contract.
add_test(NAME apps_bench_paper_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_paper_smoke.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/bench_paper_smoke)
set_tests_properties(apps_bench_paper_smoke PROPERTIES LABELS apps TIMEOUT 400)
# `earol bench tracking`: one maze seed with and without the target, the contract's fields (~40 s).
add_test(NAME apps_bench_tracking_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_tracking_smoke.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/bench_tracking_smoke)
set_tests_properties(apps_bench_tracking_smoke PROPERTIES LABELS apps TIMEOUT 400)
# `earol bench localization --laps`: the streamed long-run memory benchmark's JSON contract (~5 s).
add_test(NAME apps_bench_localization_laps COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_localization_laps.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/bench_localization_laps)
set_tests_properties(apps_bench_localization_laps PROPERTIES LABELS apps TIMEOUT 120)
# `earol bench localization --mode earol,baseline`: both modes over one recording equal separate runs (~10 s).
add_test(NAME apps_bench_localization_modes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_localization_modes.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/bench_localization_modes)
set_tests_properties(apps_bench_localization_modes PROPERTIES LABELS apps TIMEOUT 120)
# `earol bench reloc` on the maze with 6 restarts: the relocalization JSON contract (seconds).
add_test(NAME apps_bench_reloc_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_reloc_smoke.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/bench_reloc_smoke)
set_tests_properties(apps_bench_reloc_smoke PROPERTIES LABELS apps TIMEOUT 120)
# RunStatus: when an `earol lio` run counts as diverged or lost (unit tests of apps/earol/run_status.cpp).
earol_add_test(test_apps_run_status MODULE apps
               SOURCES test_run_status.cpp ${PROJECT_SOURCE_DIR}/apps/earol/run_status.cpp
               LIBS earol::lio)
target_include_directories(test_apps_run_status PRIVATE ${PROJECT_SOURCE_DIR}/apps/earol)
# `earol lio` on a recording whose LiDAR goes blank: exit 1, diverged, stop_reason, outputs (~3 s).
add_test(NAME apps_lio_lost_track COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lio_lost_track.sh $<TARGET_FILE:earol_app> ${PROJECT_SOURCE_DIR}/tests/io/ros2_bag_tool.py ${CMAKE_CURRENT_BINARY_DIR}/lio_lost_track)
set_tests_properties(apps_lio_lost_track PROPERTIES LABELS apps TIMEOUT 120)
# `earol lio --save-map` on one maze recording, `--load-map` on a second from another start (~40 s).
add_test(NAME apps_lio_site_map COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lio_site_map.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/lio_site_map)
set_tests_properties(apps_lio_site_map PROPERTIES LABELS apps TIMEOUT 300)
# `earol record` with a PCD world with far outliers, sparse / far / infeasible TUM paths and --ground-z (~25 s).
add_test(NAME apps_record_user_world COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/record_user_world.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_SOURCE_DIR}/user_world_tool.py ${CMAKE_CURRENT_BINARY_DIR}/record_user_world)
set_tests_properties(apps_record_user_world PROPERTIES LABELS apps TIMEOUT 300 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# `earol sim` on a world file says what the file lacks for a mission.
earol_cli_test(apps_sim_world_file_refused 2 "has no mission" sim --world config/worlds/warehouse.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/sim_world_file)
# `earol lio --mount` checked against gravity at rest (~5 s).
add_test(NAME apps_lio_mount_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lio_mount_check.sh $<TARGET_FILE:earol_app> ${CMAKE_CURRENT_BINARY_DIR}/lio_mount_check)
set_tests_properties(apps_lio_mount_check PROPERTIES LABELS apps TIMEOUT 120)
earol_cli_test(apps_record_bad_world_voxel 2 "--world-voxel-m" record --world ${CMAKE_CURRENT_BINARY_DIR}/none.pcd --world-voxel-m 0 --out ${CMAKE_CURRENT_BINARY_DIR}/x.bag)
earol_cli_test(apps_record_bad_path_anchor 2 "--path-anchor" record --world maze --path-anchor centroid --out ${CMAKE_CURRENT_BINARY_DIR}/x.bag)
# Sharded bench runs: the stable run → shard assignment and the merge's checks (apps/earol/bench_shard.cpp, seconds).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
earol_add_test(test_apps_bench_shard MODULE apps
               SOURCES test_bench_shard.cpp ${PROJECT_SOURCE_DIR}/apps/earol/bench_shard.cpp
                       ${PROJECT_SOURCE_DIR}/apps/earol/bench_jobs.cpp ${PROJECT_SOURCE_DIR}/apps/earol/app_common.cpp
               LIBS earol::core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(test_apps_bench_shard PRIVATE ${PROJECT_SOURCE_DIR}/apps/earol)
# `earol bench merge`: a shard set without shard 2 exits 2 naming its runs; shards of other options are refused.
set(_merge ${CMAKE_CURRENT_BINARY_DIR}/bench_merge)
file(WRITE ${_merge}/shard-1/shard.json [=[{"bench": "tracking", "options": {"world": "maze", "seeds": [1]}, "shard": {"index": 1, "count": 2}, "runs_dir": ".", "runs": []}]=])
file(WRITE ${_merge}/other/shard.json [=[{"bench": "tracking", "options": {"world": "maze", "seeds": [1, 2]}, "shard": {"index": 2, "count": 2}, "runs_dir": ".", "runs": []}]=])
earol_cli_test(apps_bench_merge_missing_shard 2 "no_target_s1" bench merge ${_merge}/shard-1 --out ${_merge}/out)
earol_cli_test(apps_bench_merge_other_options 2 "other options" bench merge ${_merge}/shard-1 ${_merge}/other --out ${_merge}/out)
earol_cli_test(apps_bench_merge_not_a_shard 2 "holds no shard.json" bench merge ${_merge} --out ${_merge}/out)
earol_cli_test(apps_bench_paper_bad_shard 2 "--shard" bench paper --out ${_merge}/paper --shard 4/3)
# A tracking shard that owns none of seed 31's two flights (both hash to shard 1/2) flies nothing and writes its manifest.
earol_cli_test(apps_bench_tracking_empty_shard 0 "shard 2/2, 0 of 2 runs" bench tracking --world maze --seeds 31 --shard 2/2 --out ${_merge}/tracking_shard_2)
earol_cli_test(apps_bench_tracking_shard_needs_out 2 "--shard needs --out" bench tracking --world maze --seeds 31 --shard 1/2)
