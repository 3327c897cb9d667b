# The dashboard: sources in src/, npm packages pinned by package-lock.json (installed by
# deploy/install-deps.sh with `npm ci`), bundled by build.mjs (esbuild) into the build tree and
# installed beside the daemon (share/adhpack/dashboard).
set(ADH_DASHBOARD_BUILD_DIR ${CMAKE_BINARY_DIR}/dashboard CACHE INTERNAL "the bundled dashboard of this build tree")
find_program(ADH_NODE NAMES node nodejs)
if(ADH_NODE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/esbuild/package.json)
  file(GLOB_RECURSE _dashboard_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
  set(_stamp ${ADH_DASHBOARD_BUILD_DIR}/.bundled)
  add_custom_command(OUTPUT ${_stamp}
    COMMAND ${ADH_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${ADH_DASHBOARD_BUILD_DIR}
    COMMAND ${CMAKE_COMMAND} -E touch ${_stamp}
    DEPENDS ${_dashboard_sources} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "Bundling the dashboard (esbuild)")
  add_custom_target(adh_dashboard ALL DEPENDS ${_stamp})
  set(ADH_DASHBOARD_BUILT ON CACHE INTERNAL "")
  install(DIRECTORY ${ADH_DASHBOARD_BUILD_DIR}/ DESTINATION share/adhpack/dashboard PATTERN ".bundled" EXCLUDE)
else()
  set(ADH_DASHBOARD_BUILT OFF CACHE INTERNAL "")
  message(WARNING "The dashboard is not bundled: node or server/dashboard/node_modules is missing "
                  "(deploy/install-deps.sh runs `npm ci` there). adhpackd then serves the API without it.")
endif()
