// The little PKI a DDS Security keystore needs, over libssl3 (EVP, X509, PKCS7):
// ECDSA P-256 keys (prime256v1, the curve Cyclone's auth plugin supports beside RSA-2048),
// X.509 v3 certificates (self-signed CAs; identities signed by a CA) and S/MIME signing
// and verification of XML documents exactly as `openssl smime -sign -text` does
// (detached, text mode), which is what Cyclone's access-control plugin reads.
//
// Files are PEM. Private keys are written unencrypted with mode 0600 (Cyclone reads them
// without a password); their directory's permissions are the keystore's business.
// Errors: std::runtime_error with the operation, the file and OpenSSL's error queue.
#pragma once

#include <cstdint>
#include <ctime>
#include <string>

namespace cefc::security {

/// A certificate's subject: CN and O. Neither may contain , / | = (Cyclone splits
/// subject names on those).
struct Subject {
  std::string common_name;
  std::string organization = "cefc";
  /// RFC 2253 form as Cyclone prints it, e.g. "CN=robot_3,O=cefc".
  std::string rfc2253() const;
};

/// Validity window [not_before, not_after] as UNIX times [s].
struct Validity {
  std::time_t not_before = 0;
  std::time_t not_after = 0;
  /// [now - 60 s, now + days]; the minute back absorbs clock skew between hosts.
  static Validity days_from_now(double days);
};

/// Writes a new P-256 private key to key_path (0600).
void write_new_key(const std::string& key_path);

/// Writes a self-signed CA certificate (basicConstraints CA:TRUE, keyCertSign) for the
/// key in key_path.
void write_ca_certificate(const std::string& key_path, const Subject& subject,
                          const Validity& validity, const std::string& cert_path);

/// Writes a certificate for the public key of subject_key_path, issued by the CA
/// (ca_cert_path, ca_key_path), for digital signatures (an identity).
void write_issued_certificate(const std::string& subject_key_path, const Subject& subject,
                              const Validity& validity, const std::string& ca_cert_path,
                              const std::string& ca_key_path, const std::string& cert_path);

/// S/MIME-signs document (text mode, detached, signer certificate included) with the
/// CA and writes it to out_path.
void write_signed_document(const std::string& document, const std::string& ca_cert_path,
                           const std::string& ca_key_path, const std::string& out_path);

/// Verifies signed_path against the CA certificate (the signer must be that CA's
/// certificate, as Cyclone requires) and returns the signed document. Throws on a bad
/// signature or a document not signed by that CA.
std::string verify_signed_document(const std::string& signed_path, const std::string& ca_cert_path);

/// Verifies that cert_path was issued by ca_cert_path and is valid at `at`.
bool certificate_valid(const std::string& cert_path, const std::string& ca_cert_path, std::time_t at);

/// The certificate's subject in RFC 2253 form.
std::string certificate_subject(const std::string& cert_path);

/// True when the public key of cert_path belongs to the private key of key_path.
bool key_matches_certificate(const std::string& key_path, const std::string& cert_path);

/// UTC "YYYY-MM-DDTHH:MM:SSZ" (the xs:dateTime form of permissions validity).
std::string xml_datetime(std::time_t t);

}  // namespace cefc::security
