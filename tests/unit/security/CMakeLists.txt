# Tests of security/: the keystore on disk (CAs, identities, signed documents, re-issue,
# expiry), the permissions table, and the config generator's <Security> section. No DDS
# traffic: the one participant made here is refused before its domain exists.
cefc_add_test(NAME security_keystore_test SOURCES keystore_test.cpp LIBS cefc_security cefc_dds
              LABELS unit)
