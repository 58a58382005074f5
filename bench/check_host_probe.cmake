# HostProbe.JsonFields: `host_probe --json` with a tiny budget prints one JSON object whose
# measured fields are all present and positive, and its text form one line; a bad argument is
# exit 2 naming it. No timing is judged: the values depend on the machine and its load.
# Usage: cmake -DEXE=path/to/host_probe -P check_host_probe.cmake
execute_process(COMMAND ${EXE} --json --budget 0.005 RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "host_probe --json exited ${rc}: ${err}")
endif()
string(JSON isa ERROR_VARIABLE json_err GET "${out}" isa)
if(json_err)
    message(FATAL_ERROR "host_probe --json did not print a JSON object with \"isa\" (${json_err}):\n${out}")
endif()
if(NOT isa MATCHES "^(avx512|avx2|baseline)$")
    message(FATAL_ERROR "host_probe --json: isa '${isa}' is not avx512, avx2 or baseline")
endif()
foreach(key cpus l2_bytes l3_bytes compute_gflops_1t compute_gflops_2t compute_ratio_2t_1t
            triad_l2_bytes_per_thread triad_l2_gbs_1t triad_l2_gbs_2t
            triad_l3_bytes_per_thread triad_l3_gbs_1t triad_l3_gbs_2t
            triad_dram_bytes_per_thread triad_dram_gbs_1t triad_dram_gbs_2t
            cpu_share_1t omp_region_us omp_region_after_idle_us first_touch_s seconds)
    string(JSON v ERROR_VARIABLE json_err GET "${out}" ${key})
    if(json_err)
        message(FATAL_ERROR "host_probe --json has no field ${key}:\n${out}")
    endif()
    if(NOT v MATCHES "^[0-9]+(\\.[0-9]+)?$" OR v EQUAL 0)
        message(FATAL_ERROR "host_probe --json: ${key} = '${v}' is not a positive number:\n${out}")
    endif()
endforeach()
# The L2-sized arrays fit the L2, the DRAM-sized ones do not fit the L3.
string(JSON l2 GET "${out}" l2_bytes)
string(JSON l3 GET "${out}" l3_bytes)
string(JSON small GET "${out}" triad_l2_bytes_per_thread)
string(JSON big GET "${out}" triad_dram_bytes_per_thread)
if(small GREATER l2 OR NOT big GREATER l3)
    message(FATAL_ERROR "host_probe: arrays of ${small} and ${big} B a thread, not within the L2 "
                        "(${l2} B) and beyond the L3 (${l3} B)")
endif()

execute_process(COMMAND ${EXE} --budget 0.005 RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0 OR NOT out MATCHES "^host_probe: compute [^\n]*\n$")
    message(FATAL_ERROR "host_probe's text form is not one line 'host_probe: compute ...' (exit ${rc}):\n${out}")
endif()
execute_process(COMMAND ${EXE} --budget soon RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--budget 'soon' is not a number of seconds")
    message(FATAL_ERROR "host_probe --budget soon: exit ${rc}, not 2 with the argument named:\n${err}")
endif()
