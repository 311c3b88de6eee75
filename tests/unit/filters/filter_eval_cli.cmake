# cmake -DEXE=<twistmocap> -DWORK=<dir> -DDATA=<tests/data> -P filter_eval_cli.cmake
# `twistmocap filter-eval` on a BROAD extract against published results written here, with known
# numbers: the rows it reads (β, Kp, Ki, the per-trial RMSE), the rows it runs (--filter), the JSON
# it writes (parsed back, a trial name with a quote in it), and a results file that is not JSON.

cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/results)

include(${CMAKE_CURRENT_LIST_DIR}/../../support/run_cli.cmake)

function(expect_match text regex)
  if(NOT "${text}" MATCHES "${regex}")
    message(FATAL_ERROR "expected a match of '${regex}' in:\n${text}")
  endif()
endfunction()

function(expect_not_in text what)
  string(FIND "${text}" "${what}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "did not expect '${what}' in:\n${text}")
  endif()
endfunction()

set(trial [=[trial "q"]=])  # a name JSON must escape
file(COPY_FILE ${DATA}/broad/02_undisturbed_slow_rotation_B_38s-53s.hdf5 "${WORK}/${trial}.hdf5")
# Published results for this trial (and another, to be ignored), keys in BROAD's layout.
file(WRITE ${WORK}/results/results_madgwick_average_rmse.json [=[
{"tagp_parameters": {"beta": 0.15}, "groups": {"all_trials": {"tagp_parameters": {"total_rmse_deg": 9.0}}},
 "trials": {"other": {"tagp_parameters": {"total_rmse_deg": 7, "heading_rmse_deg": 7, "inclination_rmse_deg": 7}},
            "trial \"q\"": {"tagp_parameters": {"total_rmse_deg": 1.25, "heading_rmse_deg": 2.5,
                                                "inclination_rmse_deg": 0.125}}}}
]=])
file(WRITE ${WORK}/results/results_mahony_average_rmse.json [=[
{"tagp_parameters": {"Kp": 0.5, "Ki": 0.002},
 "trials": {"trial \"q\"": {"tagp_parameters": {"total_rmse_deg": 3.5, "heading_rmse_deg": 3.0, "inclination_rmse_deg": 1.5}}}}
]=])

# Madgwick only: ours (β from --beta), the published setup (β from the JSON), both published rows.
run(0 out filter-eval --broad "${WORK}/${trial}.hdf5" --results-dir ${WORK}/results --filter madgwick --beta 0.2
    --json ${WORK}/madgwick.json)
expect_in("${out}" "trial ${trial}: 4286 samples at 285.714 Hz, 3694 evaluated")
expect_in("${out}" "ours: Madgwick beta=0.2 + bias/rejection, 9D")
expect_in("${out}" "ours: Madgwick beta=0.15 plain (published setup)")
expect_match("${out}" "published: Madgwick beta=0.15 \\(BROAD, TAGP\\) +1\\.250 +2\\.500 +0\\.125\n")
expect_match("${out}" "published: Mahony Kp=0.5 Ki=0.002 \\(BROAD, TAGP\\) +3\\.500 +3\\.000 +1\\.500\n")
expect_not_in("${out}" "Tian")
expect_not_in("${out}" "note:")

file(READ ${WORK}/madgwick.json j)
string(JSON name GET "${j}" trials 0 trial)
if(NOT name STREQUAL trial)
  message(FATAL_ERROR "JSON trial name '${name}', expected '${trial}'")
endif()
string(JSON n LENGTH "${j}" trials 0 results)
string(JSON evaluated GET "${j}" trials 0 evaluated)
string(JSON pub GET "${j}" trials 0 results 2 filter)
string(JSON ours GET "${j}" trials 0 results 2 ours)
string(JSON total GET "${j}" trials 0 results 2 total_rmse_deg)
string(JSON incl GET "${j}" trials 0 results 3 inclination_rmse_deg)
string(JSON mine GET "${j}" trials 0 results 0 ours)
if(NOT n EQUAL 4 OR NOT evaluated EQUAL 3694 OR NOT pub STREQUAL "published: Madgwick beta=0.15 (BROAD, TAGP)"
   OR ours OR NOT total EQUAL 1.25 OR NOT incl EQUAL 1.5 OR NOT mine)
  message(FATAL_ERROR "unexpected JSON: ${j}")
endif()

# Tian only, 9D and 6D; "all" and "both" run every filter; an unknown name is bad usage.
run(0 out filter-eval --broad "${WORK}/${trial}.hdf5" --results-dir ${WORK}/results --filter tian --with-6d)
expect_in("${out}" "ours: adaptive-gain complementary (Tian), 9D")
expect_in("${out}" "ours: adaptive-gain complementary (Tian), 6D")
expect_not_in("${out}" "ours: Madgwick")
foreach(all all both)
  run(0 out filter-eval --broad "${WORK}/${trial}.hdf5" --results-dir ${WORK}/results --filter ${all})
  expect_in("${out}" "ours: VQF tau_acc=3s tau_mag=20s, 9D (default)")
  expect_in("${out}" "ours: adaptive-gain complementary (Tian), 9D")
  expect_in("${out}" "ours: Madgwick beta=0.1 + bias/rejection, 9D")
  expect_not_in("${out}" "mean over trials")  # one trial: no summary table
endforeach()

# Two trials: the summary table (means, and against the published Madgwick per trial), the default
# marked in the JSON on exactly the VQF 9D row, in the trial results and in the summary.
file(COPY_FILE "${WORK}/${trial}.hdf5" "${WORK}/results/${trial}.hdf5")
run(0 out filter-eval --broad "${WORK}/${trial}.hdf5" --broad "${WORK}/results/${trial}.hdf5" --results-dir ${WORK}/results
    --json ${WORK}/all.json)
expect_in("${out}" "mean over trials:")
expect_match("${out}" "published: Madgwick beta=0.15 \\(BROAD, TAGP\\) +1\\.250 +2\\.500 +0\\.125 +2 ")
expect_match("${out}" "published: Mahony Kp=0.5 Ki=0.002 \\(BROAD, TAGP\\) +3\\.500 +3\\.000 +1\\.500 +2 +0 of 2\n")
file(READ ${WORK}/all.json j)
string(JSON nres LENGTH "${j}" trials 1 results)
set(defaults "")
math(EXPR last "${nres} - 1")
foreach(i RANGE ${last})
  string(JSON d GET "${j}" trials 1 results ${i} default)
  if(d)
    string(JSON f GET "${j}" trials 1 results ${i} filter)
    list(APPEND defaults "${f}")
  endif()
endforeach()
if(NOT defaults STREQUAL "ours: VQF tau_acc=3s tau_mag=20s, 9D (default)")
  message(FATAL_ERROR "default rows: '${defaults}' in ${j}")
endif()
string(JSON s0 GET "${j}" summary 0 filter)
string(JSON s0d GET "${j}" summary 0 default)
string(JSON s0n GET "${j}" summary 0 trials)
string(JSON s0t GET "${j}" summary 0 mean_total_rmse_deg)
string(JSON t0 GET "${j}" trials 0 results 0 total_rmse_deg)
string(JSON s0b GET "${j}" summary 0 trials_better_than_published_madgwick)
if(NOT s0 STREQUAL defaults OR NOT s0d OR NOT s0n EQUAL 2 OR NOT s0t EQUAL t0)
  message(FATAL_ERROR "unexpected summary: ${j}")
endif()
# Our VQF on this extract against the written-in published 1.25°: better exactly when its RMSE is lower.
if(t0 LESS 1.25)
  set(expect_better 2)
else()
  set(expect_better 0)
endif()
if(NOT s0b EQUAL expect_better)
  message(FATAL_ERROR "summary says ${s0b} trials better than 1.25°, RMSE ${t0}")
endif()
run(2 out filter-eval --broad "${WORK}/${trial}.hdf5" --filter complementary)

# A results file that is not JSON is named and skipped; the other one still counts.
file(WRITE ${WORK}/results/results_mahony_average_rmse.json "{\"trials\": ")
run(0 out filter-eval --broad "${WORK}/${trial}.hdf5" --results-dir ${WORK}/results --filter madgwick)
expect_in("${out}" "results_mahony_average_rmse.json is not valid JSON: ignored")
expect_in("${out}" "published: Madgwick beta=0.15 (BROAD, TAGP)")
expect_not_in("${out}" "Mahony")
# No results at all, and a trial the results do not name: one note each.
run(0 out filter-eval --broad "${WORK}/${trial}.hdf5" --results-dir ${WORK}/none --filter tian)
expect_in("${out}" "note: no published results found in ${WORK}/none")
run(0 out filter-eval --broad ${DATA}/broad/02_undisturbed_slow_rotation_B_38s-53s.hdf5 --results-dir ${WORK}/results
    --filter tian)
expect_in("${out}" "note: the published results have no trial named 02_undisturbed_slow_rotation_B_38s-53s")
# The JSON cannot be written: exit 1.
run(1 out filter-eval --broad "${WORK}/${trial}.hdf5" --filter tian --json ${WORK}/no/such/dir/out.json)
