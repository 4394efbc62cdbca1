#include "security/pki.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "runtime/files.hpp"
#include "runtime/format.hpp"

namespace cefc::security {
namespace {

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using CertPtr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using P7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using ExtPtr = std::unique_ptr<X509_EXTENSION, Deleter<X509_EXTENSION, X509_EXTENSION_free>>;
using BnPtr = std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>>;

// The operation, then OpenSSL's queued errors (emptied).
[[noreturn]] void fail(const std::string& what) {
  std::string msg = "cefc keys: " + what;
  unsigned long e = 0;
  char buf[256];
  while ((e = ERR_get_error()) != 0) {
    ERR_error_string_n(e, buf, sizeof buf);
    msg += std::string(" [") + buf + "]";
  }
  throw std::runtime_error(msg);
}

BioPtr open_read(const std::string& path) {
  BioPtr b(BIO_new_file(path.c_str(), "r"));
  if (!b) fail("cannot read " + path);
  return b;
}

KeyPtr read_key(const std::string& path) {
  BioPtr b = open_read(path);
  KeyPtr k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) fail("no PEM private key in " + path);
  return k;
}

CertPtr read_cert(const std::string& path) {
  BioPtr b = open_read(path);
  CertPtr c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) fail("no PEM certificate in " + path);
  return c;
}

// Writes through a temporary file and renames, so a reader never sees half a file.
void write_file(const std::string& path, const std::string& text, mode_t mode) {
  try {
    runtime::write_file_atomic(path, text, mode);
  } catch (const std::runtime_error& e) {
    fail(e.what());
  }
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return n > 0 ? std::string(data, static_cast<std::size_t>(n)) : std::string();
}

void add_ext(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  ExtPtr ext(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value));
  if (!ext || X509_add_ext(cert, ext.get(), -1) != 1) fail(std::string("certificate extension ") + value);
}

void set_name(X509_NAME* name, const Subject& s) {
  // O first: RFC 2253 prints the most specific entry first, so the name reads "CN=..,O=..".
  for (const auto& [field, value] : {std::pair{"O", &s.organization}, {"CN", &s.common_name}}) {
    if (value->empty()) continue;
    if (X509_NAME_add_entry_by_txt(name, field, MBSTRING_UTF8,
                                   reinterpret_cast<const unsigned char*>(value->c_str()), -1, -1,
                                   0) != 1) {
      fail(std::string("subject ") + field + "=" + *value);
    }
  }
}

void check_subject(const Subject& s) {
  for (const std::string* v : {&s.common_name, &s.organization}) {
    if (v->find_first_of(",/|=<>&\"'") != std::string::npos) {
      throw std::invalid_argument("cefc keys: subject value \"" + *v +
                                  "\" contains one of , / | = < > & \" ' (not allowed)");
    }
  }
  if (s.common_name.empty()) throw std::invalid_argument("cefc keys: subject CN is empty");
}

// A new certificate for key's public half: serial, window, subject, issuer name.
CertPtr new_cert(EVP_PKEY* key, const Subject& subject, const Validity& v, X509* issuer) {
  check_subject(subject);
  if (!(v.not_after > v.not_before)) {
    throw std::invalid_argument("cefc keys: validity not_after (" + xml_datetime(v.not_after) +
                                ") must be after not_before (" + xml_datetime(v.not_before) + ")");
  }
  CertPtr c(X509_new());
  if (!c) fail("X509_new");
  X509_set_version(c.get(), 2);
  unsigned char serial[16];
  if (RAND_bytes(serial, sizeof serial) != 1) fail("RAND_bytes");
  serial[0] &= 0x7f;  // positive
  BnPtr bn(BN_bin2bn(serial, sizeof serial, nullptr));
  if (!bn || !BN_to_ASN1_INTEGER(bn.get(), X509_get_serialNumber(c.get()))) fail("serial number");
  if (!ASN1_TIME_set(X509_getm_notBefore(c.get()), v.not_before) ||
      !ASN1_TIME_set(X509_getm_notAfter(c.get()), v.not_after)) {
    fail("validity window");
  }
  if (X509_set_pubkey(c.get(), key) != 1) fail("X509_set_pubkey");
  set_name(X509_get_subject_name(c.get()), subject);
  X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : X509_get_subject_name(c.get()));
  return c;
}

std::string pem_of(X509* c) {
  BioPtr b(BIO_new(BIO_s_mem()));
  if (!b || PEM_write_bio_X509(b.get(), c) != 1) fail("PEM_write_bio_X509");
  return bio_text(b.get());
}

}  // namespace

std::string Subject::rfc2253() const {
  // What X509_NAME_print_ex(XN_FLAG_RFC2253) prints for set_name's order (Cyclone's form).
  std::string s;
  if (!organization.empty()) s = "O=" + organization;
  return "CN=" + common_name + (s.empty() ? "" : "," + s);
}

Validity Validity::days_from_now(double days) {
  if (!(days > 0) || !std::isfinite(days) || days > 36500) {
    throw std::invalid_argument("cefc keys: --days = " + std::to_string(days) + " (must be in (0, 36500])");
  }
  const std::time_t now = std::time(nullptr);
  return {now - 60, now + static_cast<std::time_t>(std::llround(days * 86400.0))};
}

std::string xml_datetime(std::time_t t) { return runtime::format_utc(t); }

void write_new_key(const std::string& key_path) {
  KeyPtr k(EVP_EC_gen("P-256"));
  if (!k) fail("EC P-256 key generation");
  BioPtr b(BIO_new(BIO_s_mem()));
  if (!b || PEM_write_bio_PrivateKey(b.get(), k.get(), nullptr, nullptr, 0, nullptr, nullptr) != 1) {
    fail("PEM_write_bio_PrivateKey");
  }
  write_file(key_path, bio_text(b.get()), 0600);
}

void write_ca_certificate(const std::string& key_path, const Subject& subject, const Validity& validity,
                          const std::string& cert_path) {
  KeyPtr k = read_key(key_path);
  CertPtr c = new_cert(k.get(), subject, validity, nullptr);
  add_ext(c.get(), c.get(), NID_basic_constraints, "critical,CA:TRUE");
  add_ext(c.get(), c.get(), NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  add_ext(c.get(), c.get(), NID_subject_key_identifier, "hash");
  if (X509_sign(c.get(), k.get(), EVP_sha256()) == 0) fail("signing CA certificate " + cert_path);
  write_file(cert_path, pem_of(c.get()), 0644);
}

void write_issued_certificate(const std::string& subject_key_path, const Subject& subject,
                              const Validity& validity, const std::string& ca_cert_path,
                              const std::string& ca_key_path, const std::string& cert_path) {
  KeyPtr k = read_key(subject_key_path);
  CertPtr ca = read_cert(ca_cert_path);
  KeyPtr ca_key = read_key(ca_key_path);
  CertPtr c = new_cert(k.get(), subject, validity, ca.get());
  add_ext(c.get(), ca.get(), NID_basic_constraints, "critical,CA:FALSE");
  add_ext(c.get(), ca.get(), NID_key_usage, "critical,digitalSignature,keyAgreement");
  add_ext(c.get(), ca.get(), NID_subject_key_identifier, "hash");
  add_ext(c.get(), ca.get(), NID_authority_key_identifier, "keyid:always");
  if (X509_sign(c.get(), ca_key.get(), EVP_sha256()) == 0) fail("signing certificate " + cert_path);
  write_file(cert_path, pem_of(c.get()), 0644);
}

void write_signed_document(const std::string& document, const std::string& ca_cert_path,
                           const std::string& ca_key_path, const std::string& out_path) {
  CertPtr ca = read_cert(ca_cert_path);
  KeyPtr key = read_key(ca_key_path);
  // The flags of `openssl smime -sign -text` (apps/smime.c): detached, streamed, text.
  const int flags = PKCS7_DETACHED | PKCS7_STREAM | PKCS7_TEXT;
  BioPtr in(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  if (!in) fail("BIO_new_mem_buf");
  P7Ptr p7(PKCS7_sign(ca.get(), key.get(), nullptr, in.get(), flags));
  if (!p7) fail("PKCS7_sign for " + out_path);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (!out || SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1) fail("SMIME_write_PKCS7 " + out_path);
  write_file(out_path, bio_text(out.get()), 0644);
}

std::string verify_signed_document(const std::string& signed_path, const std::string& ca_cert_path) {
  CertPtr ca = read_cert(ca_cert_path);
  BioPtr in = open_read(signed_path);
  BIO* content_raw = nullptr;
  P7Ptr p7(SMIME_read_PKCS7(in.get(), &content_raw));
  BioPtr content(content_raw);
  if (!p7) fail("no S/MIME document in " + signed_path);
  if (!content) fail(signed_path + " is not a detached signature");
  StorePtr store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) fail("X509_STORE");
  STACK_OF(X509)* signers = sk_X509_new_null();
  sk_X509_push(signers, ca.get());
  BioPtr out(BIO_new(BIO_s_mem()));
  // As Cyclone: the signer must be the CA certificate itself (NOINTERN), text mode.
  const int ok = PKCS7_verify(p7.get(), signers, store.get(), content.get(), out.get(),
                              PKCS7_TEXT | PKCS7_NOINTERN | PKCS7_NOVERIFY);
  sk_X509_free(signers);
  if (ok != 1) fail(signed_path + ": signature does not verify against " + ca_cert_path);
  return bio_text(out.get());
}

bool certificate_valid(const std::string& cert_path, const std::string& ca_cert_path, std::time_t at) {
  CertPtr c = read_cert(cert_path);
  CertPtr ca = read_cert(ca_cert_path);
  StorePtr store(X509_STORE_new());
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  if (!store || !ctx || X509_STORE_add_cert(store.get(), ca.get()) != 1 ||
      X509_STORE_CTX_init(ctx.get(), store.get(), c.get(), nullptr) != 1) {
    fail("X509_STORE_CTX");
  }
  X509_STORE_CTX_set_time(ctx.get(), 0, at);
  const bool ok = X509_verify_cert(ctx.get()) == 1;
  ERR_clear_error();
  return ok;
}

std::string certificate_subject(const std::string& cert_path) {
  CertPtr c = read_cert(cert_path);
  BioPtr b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(c.get()), 0, XN_FLAG_RFC2253);
  return bio_text(b.get());
}

bool key_matches_certificate(const std::string& key_path, const std::string& cert_path) {
  KeyPtr k = read_key(key_path);
  CertPtr c = read_cert(cert_path);
  const bool ok = X509_check_private_key(c.get(), k.get()) == 1;
  ERR_clear_error();
  return ok;
}

}  // namespace cefc::security
