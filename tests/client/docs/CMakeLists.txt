# The project stands on its own: no tracked file may send a reader to a document that is not in the
# repository (the physics and design references outside it). docs/physics.md, the docs/ pages and
# ARCHITECTURE.md are where such references go.
find_program(ADH_GIT git)
add_test(NAME docs_no_external_references
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/no_external_references.sh ${CMAKE_SOURCE_DIR} ${ADH_GIT})
# 77: the source tree is not a git checkout, so there is no list of tracked files to check.
set_tests_properties(docs_no_external_references PROPERTIES LABELS "client;docs" SKIP_RETURN_CODE 77 TIMEOUT 60)
