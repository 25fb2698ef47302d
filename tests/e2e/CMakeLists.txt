# The browser monitor end to end: tests/e2e/monitor_test.mjs (node's test runner) drives Debian's
# chromium with playwright-core (from the npm registry, installed here at build time from
# package-lock.json; its own browser download is never used) against the real dextwin-server.
find_program(DEXTWIN_NODE node REQUIRED DOC "Node.js, which runs the browser tests")
find_program(DEXTWIN_CHROMIUM NAMES chromium chromium-browser REQUIRED
             DOC "the Chromium the browser tests drive (Debian's chromium)")
set(e2e_npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
set(e2e_playwright ${e2e_npm_dir}/node_modules/playwright-core/index.mjs)
add_custom_command(
  OUTPUT ${e2e_playwright}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${e2e_npm_dir}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${e2e_npm_dir}
  COMMAND ${CMAKE_COMMAND} -DNPM=${DEXTWIN_NPM} -DDIR=${e2e_npm_dir}
          -P ${PROJECT_SOURCE_DIR}/cmake/npm_ci.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${e2e_playwright}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
          ${PROJECT_SOURCE_DIR}/cmake/npm_ci.cmake
  COMMENT "Installing playwright-core for the browser tests (npm ci)"
  VERBATIM)
add_custom_target(dextwin_e2e_packages ALL DEPENDS ${e2e_playwright})
add_dependencies(dextwin_e2e_packages dextwin-server dextwin)

add_test(NAME e2e.monitor
         COMMAND ${DEXTWIN_NODE} --test --test-reporter=spec
                 ${CMAKE_CURRENT_SOURCE_DIR}/monitor_test.mjs)
set_tests_properties(e2e.monitor PROPERTIES
  LABELS "e2e;integration"
  TIMEOUT 600
  ENVIRONMENT "DEXTWIN_SERVER=$<TARGET_FILE:dextwin-server>;DEXTWIN_CLI=$<TARGET_FILE:dextwin>;DEXTWIN_SCENES=${PROJECT_SOURCE_DIR}/server/scenes;DEXTWIN_SHADERS=${PROJECT_SOURCE_DIR}/shaders;DEXTWIN_E2E_ARTIFACTS=${CMAKE_CURRENT_BINARY_DIR}/artifacts;PLAYWRIGHT_CORE=${e2e_playwright};CHROMIUM=${DEXTWIN_CHROMIUM}")
