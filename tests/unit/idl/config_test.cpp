#include "dds/config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cefc::dds {
namespace {

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(ConfigXml, DefaultsStayOnLoopbackWithUnicastDiscovery) {
  ConfigOptions o;
  o.domain_id = 217;
  o.participants = 10;
  const std::string x = make_config_xml(o);
  EXPECT_TRUE(contains(x, "<Domain Id=\"217\">")) << x;
  EXPECT_TRUE(contains(x, "<NetworkInterface address=\"127.0.0.1\"/>")) << x;
  EXPECT_TRUE(contains(x, "<AllowMulticast>false</AllowMulticast>")) << x;
  EXPECT_TRUE(contains(x, "<ParticipantIndex>auto</ParticipantIndex>")) << x;
  // 10 participants + kSpareParticipantIndexes (4) = 14.
  EXPECT_TRUE(contains(x, "<MaxAutoParticipantIndex>14</MaxAutoParticipantIndex>")) << x;
  EXPECT_TRUE(contains(x, "<Peer Address=\"127.0.0.1\"/>")) << x;
  EXPECT_FALSE(contains(x, "<Tracing>"));
  EXPECT_FALSE(contains(x, "<Tag>"));
  EXPECT_FALSE(contains(x, "MaxMessageSize"));
  // Loopback is the only address in it.
  std::size_t n_addr = 0;
  for (std::size_t p = x.find("ddress=\""); p != std::string::npos; p = x.find("ddress=\"", p + 1)) {
    EXPECT_EQ(x.compare(p + 8, 10, "127.0.0.1\""), 0) << x.substr(p, 30);
    ++n_addr;
  }
  EXPECT_EQ(n_addr, 2u);
}

TEST(ConfigXml, MaxIndexCoversParticipantsAndIsCapped) {
  ConfigOptions o;
  o.participants = 40;
  EXPECT_EQ(effective_max_participant_index(o), 44);
  o.participants = 118;
  EXPECT_EQ(effective_max_participant_index(o), kMaxParticipantIndex);  // 119, not 122
  o.participants = 20;
  o.max_auto_participant_index = 25;
  EXPECT_EQ(effective_max_participant_index(o), 25);
  o.max_auto_participant_index = 19;  // below the participant count
  EXPECT_THROW(effective_max_participant_index(o), std::invalid_argument);
  o.max_auto_participant_index = 120;
  EXPECT_THROW(effective_max_participant_index(o), std::invalid_argument);
}

TEST(ConfigXml, OptionalElements) {
  ConfigOptions o;
  o.domain_id = 3;
  o.verbosity = "config";
  o.trace_file = "/tmp/cdds.log";
  o.max_message_size = 65000;
  o.discovery_tag = "study-7";
  o.peers = {"127.0.0.1", "127.0.0.1:7410"};
  const std::string x = make_config_xml(o);
  EXPECT_TRUE(contains(x, "<Verbosity>config</Verbosity>")) << x;
  EXPECT_TRUE(contains(x, "<OutputFile>/tmp/cdds.log</OutputFile>")) << x;
  EXPECT_TRUE(contains(x, "<MaxMessageSize>65000B</MaxMessageSize>")) << x;
  EXPECT_TRUE(contains(x, "<Tag>study-7</Tag>")) << x;
  EXPECT_TRUE(contains(x, "<Peer Address=\"127.0.0.1:7410\"/>")) << x;
}

TEST(ConfigXml, InvalidOptionsThrowNamingTheField) {
  const auto message = [](const ConfigOptions& o) {
    try {
      make_config_xml(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  ConfigOptions o;
  o.domain_id = 231;
  EXPECT_TRUE(contains(message(o), "domain_id = \"231\"")) << message(o);
  o = {};
  o.interface_address = "localhost";
  EXPECT_TRUE(contains(message(o), "interface_address")) << message(o);
  o = {};
  o.peers = {};
  EXPECT_TRUE(contains(message(o), "peers")) << message(o);
  o = {};
  o.peers = {"127.0.0.1:99999"};
  EXPECT_TRUE(contains(message(o), "peers")) << message(o);
  o = {};
  o.participants = 0;
  EXPECT_TRUE(contains(message(o), "participants")) << message(o);
  o = {};
  o.verbosity = "loud";
  EXPECT_TRUE(contains(message(o), "verbosity")) << message(o);
  o = {};
  o.discovery_tag = "a<b";
  EXPECT_TRUE(contains(message(o), "discovery_tag")) << message(o);
  o = {};
  o.max_message_size = 100;
  EXPECT_TRUE(contains(message(o), "max_message_size")) << message(o);
}

TEST(ConfigXml, WriteConfigFileWritesTheSameXml) {
  ConfigOptions o;
  o.domain_id = 218;
  char name[] = "/tmp/cefc_idl_config_XXXXXX";
  const int fd = mkstemp(name);
  ASSERT_GE(fd, 0);
  write_config_file(name, o);
  std::ifstream f(name);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), make_config_xml(o));
  std::remove(name);
  EXPECT_THROW(write_config_file("/nonexistent-dir/x.xml", o), std::runtime_error);
}

}  // namespace
}  // namespace cefc::dds
