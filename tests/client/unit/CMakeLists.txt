# What the client draws and decides, without a daemon: progress bars and durations, the cost rule
# before a submission, a sweep's expansion, the plots' statistics, the CSV row filter
# (client/CMakeLists.txt, adh_client_text).
if(NOT TARGET adh_client_text)
  return()
endif()
adh_add_gtest(client_text_test SOURCES client_text_test.cpp LIBS adh_client_text LABELS client TIMEOUT 60)
