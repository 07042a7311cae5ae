// The access rules (api/access.h) and their parts, as pure functions: the token's
// comparison, where a client puts it (RFC 6750 sections 2.1 and 2.3), its syntax, the
// loopback test of a peer, and the refused-request log's rate limit.
#include "api/access.h"

#include <gtest/gtest.h>

#include "api/target.h"

#include "api/bearer.h"
#include "api/constant_time.h"
#include "api/peer.h"
#include "api/rate_limited_log.h"

namespace physiod::api {
namespace {

namespace http = boost::beast::http;
using namespace std::chrono_literals;

constexpr std::string_view kToken = "0123456789abcdef0123456789abcdef";

TEST(ConstantTimeEqual, EqualOnlyForTheSameBytes) {
  EXPECT_TRUE(constant_time_equal(kToken, kToken));
  EXPECT_FALSE(constant_time_equal("0123456789abcdef0123456789abcdeF", kToken));
  EXPECT_FALSE(constant_time_equal("x123456789abcdef0123456789abcdef", kToken));
  EXPECT_FALSE(constant_time_equal("0123456789abcdef", kToken)) << "a prefix";
  EXPECT_FALSE(constant_time_equal(std::string(kToken) + "0", kToken)) << "longer";
  EXPECT_FALSE(constant_time_equal("", kToken));
  EXPECT_FALSE(constant_time_equal("", "")) << "no secret matches nothing";
  EXPECT_FALSE(constant_time_equal("a", ""));
}

TEST(BearerToken, TheSchemeIsCaseInsensitiveAndTheTokenFollowsSpaces) {
  EXPECT_EQ(bearer_token("Bearer abc"), "abc");
  EXPECT_EQ(bearer_token("bearer abc"), "abc");
  EXPECT_EQ(bearer_token("BEARER   abc  "), "abc");
  EXPECT_EQ(bearer_token("Bearer"), std::nullopt);
  EXPECT_EQ(bearer_token("Bearer "), std::nullopt);
  EXPECT_EQ(bearer_token("Bearerabc"), std::nullopt);
  EXPECT_EQ(bearer_token("Basic YWxhZGRpbjpvcGVuc2VzYW1l"), std::nullopt);
  EXPECT_EQ(bearer_token(""), std::nullopt);
}

TEST(QueryToken, TheFirstTokenParameterPercentDecoded) {
  EXPECT_EQ(query_token("token=abc"), "abc");
  EXPECT_EQ(query_token("a=1&token=abc&token=def"), "abc");
  EXPECT_EQ(query_token("a=1&token=a%2Db"), "a-b");
  EXPECT_EQ(query_token("tokens=abc"), std::nullopt);
  EXPECT_EQ(query_token("xtoken=abc"), std::nullopt);
  EXPECT_EQ(query_token("token"), std::nullopt);
  EXPECT_EQ(query_token("token=%zz"), std::nullopt);
  EXPECT_EQ(query_token(""), std::nullopt);
}

TEST(TokenSyntax, UnreservedCharactersOfAUsefulLength) {
  EXPECT_EQ(token_syntax_error(kToken), "");
  EXPECT_EQ(token_syntax_error("A-b.c_d~e0123456789"), "");
  EXPECT_NE(token_syntax_error("short"), "");
  EXPECT_NE(token_syntax_error(std::string(kMaxTokenChars + 1, 'a')), "");
  for (const std::string bad : {"0123456789abcdef 0", "0123456789abcdef+0", "0123456789abcdef/0",
                                "0123456789abcdef=0", "0123456789abcdef%0", "0123456789abcdef\n"}) {
    EXPECT_NE(token_syntax_error(bad), "") << bad;
  }
}

TEST(IsLoopbackPeer, Ipv4Ipv6AndMapped) {
  using boost::asio::ip::make_address;
  EXPECT_TRUE(is_loopback_peer(make_address("127.0.0.1")));
  EXPECT_TRUE(is_loopback_peer(make_address("127.1.2.3")));
  EXPECT_TRUE(is_loopback_peer(make_address("::1")));
  EXPECT_TRUE(is_loopback_peer(make_address("::ffff:127.0.0.1")));
  EXPECT_FALSE(is_loopback_peer(make_address("192.168.4.1")));
  EXPECT_FALSE(is_loopback_peer(make_address("::ffff:192.168.4.1")));
  EXPECT_FALSE(is_loopback_peer(make_address("fe80::1")));
  EXPECT_FALSE(is_loopback_peer(make_address("0.0.0.0")));
}

// A query value percent-encoded and back: every byte but the unreserved ones encoded.
TEST(PercentEncode, UnreservedAsTheyAreEverythingElseAsHexAndBack) {
  EXPECT_EQ(percent_encode("Ann-B._~9"), "Ann-B._~9");
  EXPECT_EQ(percent_encode("Ann B&c=d+%/?#"), "Ann%20B%26c%3Dd%2B%25%2F%3F%23");
  EXPECT_EQ(percent_encode("\xC3\xA9\x01"), "%C3%A9%01");
  for (const std::string s : {"", "a b", "Zo\xC3\xAB \"&=?", "2026-12-18T10:30:00+01:00"})
    EXPECT_EQ(percent_decode(percent_encode(s)), s) << s;
  EXPECT_EQ(raw_query_parameter("a=1&athlete=Ann%20B&athlete=x", "athlete"), "Ann%20B");
  EXPECT_EQ(raw_query_parameter("athlete&a=1", "athlete"), std::nullopt);
  EXPECT_EQ(raw_query_parameter("athlete=", "athlete"), "");
}

TEST(AccessNeed, FilesOpenWatchAndHealthLiveEverythingElseUnderApiTheToken) {
  EXPECT_EQ(access_need("/"), AccessNeed::open);
  EXPECT_EQ(access_need("/app.js"), AccessNeed::open);
  EXPECT_EQ(access_need("/api"), AccessNeed::open) << "not under /api/: a file name";
  EXPECT_EQ(access_need("/api/v1/health"), AccessNeed::live_read);
  EXPECT_EQ(access_need("/api/v1/watch"), AccessNeed::live_read);
  EXPECT_EQ(access_need("/api/v1/sessions"), AccessNeed::token);
  EXPECT_EQ(access_need("/api/v1/sessions/3"), AccessNeed::token);
  EXPECT_EQ(access_need("/api/v1/sessions/3/export.csv"), AccessNeed::token);
  EXPECT_EQ(access_need("/api/v1/health/x"), AccessNeed::token);
  EXPECT_EQ(access_need("/api/v2/anything"), AccessNeed::token);
  EXPECT_EQ(access_need("/api/v1/openapi.json"), AccessNeed::open) << "the document holds no data";
}

struct AccessCase {
  const char* what;
  http::verb method;
  std::string_view path;
  std::string query;
  std::string authorization;
  bool loopback;
  bool open_read;
  AccessVerdict expected;
};

TEST(Authorize, TheTable) {
  const std::string bearer = "Bearer " + std::string(kToken);
  const std::string query = "token=" + std::string(kToken);
  using V = AccessVerdict;
  const http::verb get = http::verb::get, post = http::verb::post, head = http::verb::head;
  const std::vector<AccessCase> cases = {
      {"a file, from anywhere", get, "/index.html", "", "", false, false, V::allowed},
      {"health from loopback", get, "/api/v1/health", "", "", true, false, V::allowed},
      {"watch from loopback", get, "/api/v1/watch", "", "", true, false, V::allowed},
      {"health from loopback, a wrong token does not matter", get, "/api/v1/health", "", "Bearer nope", true, false,
       V::allowed},
      {"health from elsewhere", get, "/api/v1/health", "", "", false, false, V::no_token},
      {"watch from elsewhere", get, "/api/v1/watch", "", "", false, false, V::no_token},
      {"watch from elsewhere with ?token", get, "/api/v1/watch", query, "", false, false, V::allowed},
      {"watch from elsewhere with a wrong ?token", get, "/api/v1/watch", "token=nope", "", false, false,
       V::wrong_token},
      {"watch from elsewhere, open_read", get, "/api/v1/watch", "", "", false, true, V::allowed},
      {"health from elsewhere, open_read", head, "/api/v1/health", "", "", false, true, V::allowed},
      {"a write without a token, from loopback", post, "/api/v1/sessions", "", "", true, false, V::no_token},
      {"a write without a token, open_read", post, "/api/v1/sessions", "", "", true, true, V::no_token},
      {"a write with a wrong token", post, "/api/v1/sessions", "", "Bearer nope", true, false, V::wrong_token},
      {"a write with the token", post, "/api/v1/sessions", "", bearer, false, false, V::allowed},
      {"a write with the token in its URL", post, "/api/v1/sessions/1/stop", query, "", true, false, V::no_token},
      {"an export with the token", get, "/api/v1/sessions/1", "", bearer, false, false, V::allowed},
      {"an export with ?token (a download link)", get, "/api/v1/sessions/1", "a=1&" + query, "", false, false,
       V::allowed},
      {"an export, HEAD with ?token", head, "/api/v1/sessions/1", query, "", false, false, V::allowed},
      {"an export without", get, "/api/v1/sessions/1", "", "", true, false, V::no_token},
      {"the header wins over the query", get, "/api/v1/sessions/1", query, "Bearer nope", false, false,
       V::wrong_token},
      {"another scheme", get, "/api/v1/sessions/1", "", "Basic YWxhZGRpbjpvcGVuc2VzYW1l", false, false, V::no_token},
      {"a lower-case scheme", get, "/api/v1/sessions/1", "", "bearer " + std::string(kToken), false, false,
       V::allowed},
      {"a prefix of the token", get, "/api/v1/sessions/1", "", "Bearer " + std::string(kToken.substr(0, 20)), false,
       false, V::wrong_token},
  };
  for (const AccessCase& c : cases) {
    const AccessDecision d = authorize({c.method, c.path, c.query, c.authorization, c.loopback},
                                       AccessPolicy{std::string(kToken), c.open_read});
    EXPECT_EQ(d.verdict, c.expected) << c.what << ": " << d.message;
    EXPECT_EQ(d.message.find(kToken), std::string::npos) << c.what << ": the message never holds the token";
    if (d.verdict != AccessVerdict::allowed) {
      EXPECT_FALSE(d.message.empty()) << c.what;
    }
  }
}

TEST(Authorize, NoTokenConfiguredRefusesEveryToken) {
  const AccessDecision d = authorize({http::verb::get, "/api/v1/sessions/1", "", "Bearer ", false}, AccessPolicy{});
  EXPECT_NE(d.verdict, AccessVerdict::allowed);
  EXPECT_EQ(authorize({http::verb::get, "/api/v1/sessions/1", "token=", "", false}, AccessPolicy{}).verdict,
            AccessVerdict::wrong_token);
}

TEST(RateLimitedLog, OneLinePerIntervalAndTheHeldBackCounted) {
  RateLimitedLog log(1s);
  const auto t0 = RateLimitedLog::Clock::time_point{} + 100s;
  EXPECT_EQ(log.admit(t0), 0u);
  EXPECT_EQ(log.admit(t0 + 10ms), std::nullopt);
  EXPECT_EQ(log.admit(t0 + 999ms), std::nullopt);
  EXPECT_EQ(log.admit(t0 + 1s), 2u) << "the two held back";
  EXPECT_EQ(log.admit(t0 + 3s), 0u);
}

}  // namespace
}  // namespace physiod::api
