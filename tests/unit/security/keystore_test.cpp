// security/: keystore layout, certificates chaining to their CA, S/MIME documents that
// verify against the permissions CA (and stop verifying when edited), the permissions
// table per role, re-issue and expiry, and make_config_xml's <Security> section.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "dds/config.hpp"
#include "dds/dds.hpp"
#include "security/keystore.hpp"
#include "security/pki.hpp"
#include "security/policy.hpp"

namespace cefc::security {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string without_cr(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '\r'), s.end());
  return s;
}

mode_t mode_of(const fs::path& p) {
  struct stat st {};
  ::stat(p.c_str(), &st);
  return st.st_mode & 0777;
}

std::string what_of(const auto& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

// One keystore for the suite (key generation and signing take a few ms each).
class Keystore : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cefc_keystore_test_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    make_run_keystore(*dir_, 3, InitOptions{}, IssueOptions{});
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static const fs::path& dir() { return *dir_; }
  static fs::path enc(const std::string& name) { return dir() / "enclaves" / name; }

 private:
  static fs::path* dir_;
};
fs::path* Keystore::dir_ = nullptr;

TEST_F(Keystore, HasTheSrosLayoutAndPrivateModes) {
  for (const char* f : {"public/identity_ca.cert.pem", "public/permissions_ca.cert.pem",
                        "private/identity_ca.key.pem", "private/permissions_ca.key.pem",
                        "enclaves/governance.xml", "enclaves/governance.p7s", "keystore.json"}) {
    EXPECT_TRUE(fs::is_regular_file(dir() / f)) << f;
  }
  for (const char* name : {"plant", "supervisor", "robot_1", "robot_2", "robot_3"}) {
    for (const char* f : {"key.pem", "cert.pem", "permissions.xml", "permissions.p7s", "governance.p7s",
                          "identity_ca.cert.pem", "permissions_ca.cert.pem"}) {
      EXPECT_TRUE(fs::is_regular_file(enc(name) / f)) << name << "/" << f;
    }
    EXPECT_EQ(mode_of(enc(name) / "key.pem"), 0600u) << name;
    EXPECT_EQ(check_enclave(dir(), name, std::time(nullptr)), "") << name;
  }
  EXPECT_FALSE(fs::exists(enc("robot_4")));
  EXPECT_EQ(mode_of(dir() / "private"), 0700u);
  EXPECT_EQ(mode_of(dir() / "private" / "identity_ca.key.pem"), 0600u);
  EXPECT_TRUE(is_keystore(dir()));
  EXPECT_THROW(init_keystore(dir(), InitOptions{}), std::runtime_error);  // no silent overwrite
}

TEST_F(Keystore, IdentitiesChainToTheIdentityCaOnly) {
  const auto f = enclave_files(dir(), "robot_2");
  const std::time_t now = std::time(nullptr);
  EXPECT_TRUE(certificate_valid(f.identity_cert, f.identity_ca, now));
  EXPECT_FALSE(certificate_valid(f.identity_cert, f.permissions_ca, now));
  // 365 days by default: not valid in 366 days, nor a day ago... minus the 60 s skew.
  EXPECT_FALSE(certificate_valid(f.identity_cert, f.identity_ca, now + 366 * 86400));
  EXPECT_FALSE(certificate_valid(f.identity_cert, f.identity_ca, now - 3600));
  EXPECT_TRUE(key_matches_certificate(f.private_key, f.identity_cert));
  EXPECT_FALSE(key_matches_certificate(enclave_files(dir(), "robot_1").private_key, f.identity_cert));
  EXPECT_EQ(certificate_subject(f.identity_cert), "CN=robot_2,O=cefc");
}

TEST_F(Keystore, DocumentsVerifyAgainstThePermissionsCaAndBreakWhenEdited) {
  const auto f = enclave_files(dir(), "robot_3");
  EXPECT_EQ(without_cr(verify_signed_document(f.governance, f.permissions_ca)),
            governance_xml(DataProtection::kEncrypt));
  EXPECT_EQ(without_cr(verify_signed_document(f.permissions, f.permissions_ca)), slurp(enc("robot_3") / "permissions.xml"));
  EXPECT_THROW(verify_signed_document(f.permissions, f.identity_ca), std::runtime_error);
  // robot 3 widening its own rights: the signature no longer verifies.
  std::string text = slurp(f.permissions);
  const auto at = text.find("<partition>robot/3</partition>");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 30, "<partition>robot/1</partition>");
  const fs::path forged = dir() / "forged.p7s";
  std::ofstream(forged) << text;
  EXPECT_THROW(verify_signed_document(forged.string(), f.permissions_ca), std::runtime_error);
  fs::remove(forged);
}

TEST(Policy, RobotThreeGetsExactlyItsRows) {
  const auto c = criteria_for(robot_enclave(3));
  // By hand from the table: own state and command out, neighbours' states and own pose
  // in, ticks in and readiness out and in in the default partition.
  ASSERT_EQ(c.size(), 7u);
  auto has = [&c](Access a, const std::string& topic, std::vector<std::string> parts) {
    return std::any_of(c.begin(), c.end(), [&](const Criterion& x) {
      return x.access == a && x.topic == topic && x.partitions == parts;
    });
  };
  EXPECT_TRUE(has(Access::kPublish, "cefc_RobotState", {"robot/3"}));
  EXPECT_TRUE(has(Access::kSubscribe, "cefc_RobotState", {"robot/2", "robot/4"}));
  EXPECT_TRUE(has(Access::kSubscribe, "cefc_PoseMeasurement", {"robot/3"}));
  EXPECT_TRUE(has(Access::kPublish, "cefc_VelocityCommand", {"robot/3"}));
  EXPECT_TRUE(has(Access::kSubscribe, "cefc_Tick", {""}));
  EXPECT_TRUE(has(Access::kPublish, "cefc_Ready", {""}));
  EXPECT_TRUE(has(Access::kSubscribe, "cefc_Ready", {""}));
  const std::string x = permissions_xml(robot_enclave(3), Validity{0, 86400});
  EXPECT_NE(x.find("<subject_name>CN=robot_3,O=cefc</subject_name>"), std::string::npos);
  EXPECT_NE(x.find("<not_before>1970-01-01T00:00:00Z</not_before><not_after>1970-01-02T00:00:00Z</not_after>"),
            std::string::npos);
  EXPECT_NE(x.find("<default>DENY</default>"), std::string::npos);
  EXPECT_EQ(x.find("robot/1<"), std::string::npos);
  EXPECT_EQ(x.find("robot/*"), std::string::npos);
}

TEST(Policy, PlantAndSupervisorRows) {
  const auto p = criteria_for(plant_enclave());
  ASSERT_EQ(p.size(), 6u);
  EXPECT_EQ(p[0].topic, "cefc_RobotState");
  EXPECT_EQ(p[0].partitions, std::vector<std::string>{"robot/0"});
  EXPECT_EQ(p[1].topic, "cefc_PoseMeasurement");
  EXPECT_EQ(p[1].access, Access::kPublish);
  EXPECT_EQ(p[2].topic, "cefc_VelocityCommand");
  EXPECT_EQ(p[2].access, Access::kSubscribe);
  EXPECT_EQ(p[2].partitions, std::vector<std::string>{"robot/*"});
  const auto s = criteria_for(supervisor_enclave());
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].topic, "cefc_Ready");
  EXPECT_EQ(s[0].access, Access::kSubscribe);
  EXPECT_THROW(robot_enclave(0), std::invalid_argument);
  EXPECT_EQ(enclave_by_name("robot_12").robot, 12);
  EXPECT_THROW(enclave_by_name("robot_x"), std::invalid_argument);
  EXPECT_THROW(parse_data_protection("none"), std::invalid_argument);
  EXPECT_NE(governance_xml(DataProtection::kSign).find("<data_protection_kind>SIGN<"), std::string::npos);
  EXPECT_NE(governance_xml(DataProtection::kEncrypt).find("<allow_unauthenticated_participants>false<"),
            std::string::npos);
}

TEST(Pki, XmlDatetimeIsUtc) {
  EXPECT_EQ(xml_datetime(0), "1970-01-01T00:00:00Z");
  EXPECT_EQ(xml_datetime(1700000000), "2023-11-14T22:13:20Z");  // 19675 days + 80000 s
}

TEST_F(Keystore, ExpiredPermissionsAreReportedAndReissueRestoresThem) {
  const fs::path d = enc("robot_1");
  const std::string key = slurp(d / "key.pem"), cert = slurp(d / "cert.pem");
  IssueOptions past;
  past.validity = {1577836800, 1577923200};  // 2020-01-01 .. 2020-01-02
  past.permissions_only = true;
  issue_enclave(dir(), robot_enclave(1), past);
  const std::string why = check_enclave(dir(), "robot_1", std::time(nullptr));
  EXPECT_NE(why.find("expired at 2020-01-02T00:00:00Z"), std::string::npos) << why;
  EXPECT_EQ(slurp(d / "key.pem"), key);
  EXPECT_EQ(slurp(d / "cert.pem"), cert);
  const std::string expired = slurp(d / "permissions.p7s");

  issue_enclave(dir(), robot_enclave(1), IssueOptions{});  // the re-issue: new window, same key
  EXPECT_EQ(check_enclave(dir(), "robot_1", std::time(nullptr)), "");
  EXPECT_EQ(slurp(d / "key.pem"), key);
  EXPECT_NE(slurp(d / "cert.pem"), cert);
  EXPECT_NE(slurp(d / "permissions.p7s"), expired);

  IssueOptions fresh;
  fresh.new_key = true;
  issue_enclave(dir(), robot_enclave(1), fresh);
  EXPECT_NE(slurp(d / "key.pem"), key);
  EXPECT_EQ(check_enclave(dir(), "robot_1", std::time(nullptr)), "");

  IssueOptions future;
  future.validity = {std::time(nullptr) + 86400, std::time(nullptr) + 2 * 86400};
  future.permissions_only = true;
  issue_enclave(dir(), robot_enclave(1), future);
  EXPECT_NE(check_enclave(dir(), "robot_1", std::time(nullptr)).find("not valid before"), std::string::npos);
  issue_enclave(dir(), robot_enclave(1), IssueOptions{});
  EXPECT_THROW(issue_enclave(dir() / "nothing", robot_enclave(1), IssueOptions{}), std::runtime_error);
}

TEST_F(Keystore, ConfigGeneratorEmitsTheSecuritySection) {
  dds::ConfigOptions o;
  o.domain_id = 5;
  const std::string plain = dds::make_config_xml(o);
  EXPECT_EQ(plain.find("<Security>"), std::string::npos);
  o.security = enclave_files(dir(), "plant");
  const std::string x = dds::make_config_xml(o);
  const std::string e = (fs::absolute(dir()) / "enclaves" / "plant").lexically_normal().string();
  for (const std::string& line :
       {"<IdentityCA>file:" + e + "/identity_ca.cert.pem</IdentityCA>", "<IdentityCertificate>file:" + e + "/cert.pem<",
        "<PrivateKey>file:" + e + "/key.pem<", "<PermissionsCA>file:" + e + "/permissions_ca.cert.pem<",
        "<Governance>file:" + e + "/governance.p7s<", "<Permissions>file:" + e + "/permissions.p7s<"}) {
    EXPECT_NE(x.find(line), std::string::npos) << line << "\n" << x;
  }
  // Everything else is the loopback config, unchanged.
  const auto sec = x.find("    <Security>"), end = x.find("    </Security>\n");
  ASSERT_NE(sec, std::string::npos);
  EXPECT_EQ(x.substr(0, sec) + x.substr(end + 16), plain);
  EXPECT_NO_THROW(dds::check_security_files(x));

  dds::ConfigOptions bad = o;
  bad.security.governance = "enclaves/plant/governance.p7s";
  EXPECT_NE(what_of([&] { dds::make_config_xml(bad); }).find("security.governance"), std::string::npos);
  bad = o;
  bad.security.permissions.clear();
  EXPECT_NE(what_of([&] { dds::make_config_xml(bad); }).find("security.permissions"), std::string::npos);
}

TEST_F(Keystore, ParticipantWithAMissingFileNamesIt) {
  constexpr int kDomain = 230;  // refused before the domain is created: no traffic
  dds::ConfigOptions o;
  o.domain_id = kDomain;
  o.security = enclave_files(dir(), "robot_2");
  o.security.permissions = (dir() / "enclaves" / "robot_2" / "no_such.p7s").string();
  const std::string msg = what_of([&] { dds::Participant p(kDomain, dds::make_config_xml(o)); });
  EXPECT_NE(msg.find("Permissions file " + o.security.permissions + " is missing"), std::string::npos) << msg;
  o.security = enclave_files(dir(), "robot_2");
  o.security.identity_ca = "/nonexistent/ca.pem";
  const std::string msg2 = what_of([&] { dds::check_security_files(dds::make_config_xml(o)); });
  EXPECT_NE(msg2.find("IdentityCA file /nonexistent/ca.pem"), std::string::npos) << msg2;
}

}  // namespace
}  // namespace cefc::security
