# Physics validation against analytic solutions and experiment: minutes, not seconds.
foreach(t hydrostatic dam_break bore determinism)
    sph_add_gtest(validation_${t} LABEL validation TIMEOUT 900
        SOURCES test_${t}.cpp LIBS sph_cases sph_solver)
endforeach()
