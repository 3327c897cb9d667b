# The API contract as the ecosystem reads it: schemas/openapi.json linted by Redocly CLI
# (recommended rules, warnings as errors: redocly.yaml), and a client generated from it
# (openapi-typescript + openapi-fetch) making real calls against a real adhpackd (client_test.mjs).
# The npm packages are pinned by package-lock.json and installed by deploy/install-deps.sh
# (`npm ci` here); both tests run offline after that.
find_program(ADH_NODE NAMES node nodejs)
set(_api_node_modules ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
if(ADH_NODE AND EXISTS ${_api_node_modules}/@redocly/cli/package.json
   AND EXISTS ${_api_node_modules}/openapi-typescript/package.json)
  add_test(NAME api_openapi_lint
           COMMAND ${ADH_NODE} ${_api_node_modules}/@redocly/cli/bin/cli.js lint --format stylish
                   --config ${CMAKE_CURRENT_SOURCE_DIR}/redocly.yaml ${CMAKE_SOURCE_DIR}/schemas/openapi.json)
  # No telemetry and no update check: the test sends nothing and needs no network.
  set_tests_properties(api_openapi_lint PROPERTIES
                       ENVIRONMENT "REDOCLY_TELEMETRY=off;REDOCLY_SUPPRESS_UPDATE_NOTICE=true")
  if(TARGET adhpackd)
    add_test(NAME api_generated_client
             COMMAND ${ADH_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/client_test.mjs
                     --adhpackd $<TARGET_FILE:adhpackd> --spec ${CMAKE_SOURCE_DIR}/schemas/openapi.json
                     --out ${CMAKE_CURRENT_BINARY_DIR}/generated)
  endif()
else()
  foreach(_name api_openapi_lint api_generated_client)
    add_test(NAME ${_name}
             COMMAND sh -c "echo 'tests/api/node_modules is missing: run deploy/install-deps.sh (npm ci in tests/api), then cmake again' >&2; exit 1")
  endforeach()
endif()
if(TEST api_openapi_lint)
  set_tests_properties(api_openapi_lint PROPERTIES TIMEOUT 60 LABELS "api;docs")
endif()
if(TEST api_generated_client)
  set_tests_properties(api_generated_client PROPERTIES TIMEOUT 300 LABELS "api;server")
endif()
