# cefc_security: the DDS Security keystore (docs/security.md): an identity CA and a
# permissions CA, one identity and one signed permissions document per process, a signed
# governance document; built with libssl3's EVP/X509/PKCS7 APIs (Debian's libssl-dev).
find_package(OpenSSL 3 REQUIRED)

add_library(cefc_security pki.cpp policy.cpp keystore.cpp)
target_include_directories(cefc_security PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_security PUBLIC cefc_dds PRIVATE OpenSSL::Crypto cefc_options cefc_runtime)
