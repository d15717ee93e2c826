// The [igtl] table of config/cathnav.toml: off and loopback by default, every key checked.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "cathnav/config/app_config.hpp"
#include "config/config_test_support.hpp"

using namespace cathnav;
using ::testing::HasSubstr;

namespace {
using config::test_support::load;
using config::test_support::loadError;
using config::test_support::shippedText;
std::string replaced(const std::string& text, const std::string& pattern, const std::string& with) {
  const std::string out = std::regex_replace(text, std::regex(pattern), with);
  EXPECT_NE(out, text) << "pattern not found: " << pattern;
  return out;
}
}  // namespace

TEST(IgtlConfig, ShippedFileHasTheServerOffOnLoopbackWithTargetsRefused) {
  const auto c = load(shippedText());
  EXPECT_FALSE(c.igtl.enabled);
  EXPECT_EQ(c.igtl.port, 18944);
  EXPECT_EQ(c.igtl.bind_address, "127.0.0.1");
  EXPECT_FALSE(c.igtl.accept_targets);
}

TEST(IgtlConfig, AFileWithoutTheTableStillLoadsWithTheServerOff) {
  const std::string text = shippedText();
  const auto cut = text.find("[igtl]");
  ASSERT_NE(cut, std::string::npos);
  const auto c = load(text.substr(0, cut));
  EXPECT_FALSE(c.igtl.enabled);
  EXPECT_EQ(c.igtl.port, 18944);
}

TEST(IgtlConfig, ValuesAreRead) {
  std::string t = shippedText();
  t = replaced(t, "enabled = false", "enabled = true");
  t = replaced(t, "port = 18944", "port = 18945");
  t = replaced(t, "bind_address = \"127.0.0.1\"", "bind_address = \"::1\"");
  t = replaced(t, "accept_targets = false", "accept_targets = true");
  const auto c = load(t);
  EXPECT_TRUE(c.igtl.enabled);
  EXPECT_EQ(c.igtl.port, 18945);
  EXPECT_EQ(c.igtl.bind_address, "::1");
  EXPECT_TRUE(c.igtl.accept_targets);
}

TEST(IgtlConfig, PortOutsideOneTo65535IsALoadErrorNamingTheKey) {
  EXPECT_THAT(loadError(replaced(shippedText(), "port = 18944", "port = 70000")), HasSubstr("igtl.port"));
  EXPECT_THAT(loadError(replaced(shippedText(), "port = 18944", "port = 0")), HasSubstr("out of range"));
  EXPECT_THAT(loadError(replaced(shippedText(), "port = 18944", "port = \"18944\"")), HasSubstr("expected an integer"));
}

TEST(IgtlConfig, BindAddressMustBeAnIpLiteral) {
  for (const char* bad : {"localhost", "127.0.0.256", "", "1.2.3", "0.0.0.0:18944"}) {
    const std::string e = loadError(replaced(shippedText(), "bind_address = \"127.0.0.1\"",
                                             std::string("bind_address = \"") + bad + "\""));
    EXPECT_THAT(e, HasSubstr("igtl.bind_address")) << bad;
    EXPECT_THAT(e, HasSubstr("not an IPv4 or IPv6 address")) << bad;
  }
  EXPECT_EQ(load(replaced(shippedText(), "bind_address = \"127.0.0.1\"", "bind_address = \"0.0.0.0\"")).igtl.bind_address,
            "0.0.0.0");
}

TEST(IgtlConfig, AnIncompleteOrMisspelledTableIsALoadError) {
  EXPECT_THAT(loadError(replaced(shippedText(), "accept_targets = false\n", "")), HasSubstr("igtl.accept_targets': missing"));
  EXPECT_THAT(loadError(replaced(shippedText(), "accept_targets = false", "accept_targets = false\nbind_adress = \"1.2.3.4\"")),
              HasSubstr("igtl.bind_adress': unknown key"));
}
