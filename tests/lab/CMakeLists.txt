# The lab: the framework and the question list (unit), and each family's
# experiments at the tiny profile against their specs (tests/lab/<family>/).
lookahead_add_test(test_lab SOURCES test_cells.cpp test_experiment.cpp test_questions.cpp
  LIBS lookahead::lab)
# Figures: the gnuplot scripts of figure specs (no gnuplot needed).
lookahead_add_test(test_lab_plot SOURCES test_plot.cpp LIBS lookahead::lab_report)

# lab_family_test(<family> <labels>): every .cpp of tests/lab/<family>/ in one
# suite test_lab_<family>, linked with the family's experiments whole (their
# specs register at start-up), with the family's own headers (lab/src/<family>/)
# on the include path.
function(lab_family_test family labels)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${family}/*.cpp")
  if(NOT sources OR NOT TARGET lookahead_lab_${family})
    return()
  endif()
  lookahead_add_test(test_lab_${family} SOURCES ${sources}
    LIBS "$<LINK_LIBRARY:WHOLE_ARCHIVE,lookahead_lab_${family}>" LABELS ${labels})
  target_include_directories(test_lab_${family} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    ${PROJECT_SOURCE_DIR}/lab/src/${family})
endfunction()

# Tiny runs take seconds in Release and minutes under the sanitizers: the
# rl families are not in the unit label.
lab_family_test(mpc unit)
lab_family_test(dyna slow)
lab_family_test(search slow)
lab_family_test(muzero integration)

# Every registered experiment at the tiny profile: each verdict is judge()
# of the evidence its finding carries (tests/lab/test_verdicts.cpp).
set(lab_families_whole)
foreach(family mpc dyna search muzero)
  if(TARGET lookahead_lab_${family})
    list(APPEND lab_families_whole "$<LINK_LIBRARY:WHOLE_ARCHIVE,lookahead_lab_${family}>")
  endif()
endforeach()
lookahead_add_test(test_lab_verdicts SOURCES test_verdicts.cpp LIBS ${lab_families_whole}
  LABELS slow)
