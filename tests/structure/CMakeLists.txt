# Structure: the include lines of sim/, render/ and client/ against the boundaries of
# ARCHITECTURE.md (check_includes.cmake), and the checker against a tree with known violations.
add_test(NAME Structure.IncludeBoundaries
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
add_test(NAME Structure.CheckerFindsEachViolation
         COMMAND ${CMAKE_COMMAND} -DCHECKER=${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake
                 -DFIXTURE=${CMAKE_CURRENT_SOURCE_DIR}/fixture -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/expect_violations.cmake)
set_tests_properties(Structure.IncludeBoundaries Structure.CheckerFindsEachViolation
                     PROPERTIES LABELS "structure")
