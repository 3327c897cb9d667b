# The results bundle's signatures: canonical bytes, sign/verify, tampering, hostile signature members.
adh_add_gtest(unit_bundle SOURCES signature_test.cpp LIBS adh_bundle adh_test_support LABELS unit)
