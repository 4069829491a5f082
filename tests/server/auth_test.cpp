// Tokens, their comparison and where a request may carry them; the token bucket; static-file
// path resolution and MIME types.
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "armrehab/server/auth.hpp"
#include "armrehab/server/rate_limit.hpp"
#include "armrehab/server/static_files.hpp"
#include "armrehab/server/url.hpp"

namespace armrehab::server {
namespace {

namespace fs = std::filesystem;

// A fresh directory under the system's temporary one, removed afterwards.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "armrehab_server_XXXXXX").string();
    path_ = mkdtemp(pattern.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

TEST(Token, GeneratedTokensAreHexOfTheRequestedLengthAndDiffer) {
  std::set<std::string> seen;
  for (int k = 0; k < 50; ++k) {
    const std::string t = generate_token(32);
    ASSERT_EQ(t.size(), 64u);
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos) << t;
    EXPECT_TRUE(valid_token(t));
    seen.insert(t);
  }
  EXPECT_EQ(seen.size(), 50u);
  EXPECT_THROW(generate_token(4), std::runtime_error);
}

TEST(Token, ValidTokensAreUrlSafeAndBounded) {
  EXPECT_TRUE(valid_token("abcdefghijklmnop"));
  EXPECT_TRUE(valid_token("A-Z_a.z~0123456789"));
  EXPECT_FALSE(valid_token("short"));
  EXPECT_FALSE(valid_token(std::string(kMaxTokenBytes + 1, 'a')));
  EXPECT_FALSE(valid_token("abcdefghijklmnop qr"));
  EXPECT_FALSE(valid_token("abcdefghijklmnop&x=1"));
}

TEST(Token, EqualOnlyForTheSameBytesAndLength) {
  const std::string t = "0123456789abcdef0123";
  EXPECT_TRUE(tokens_equal(t, t));
  EXPECT_FALSE(tokens_equal(t, t.substr(0, 19)));
  EXPECT_FALSE(tokens_equal(t, t + "4"));
  EXPECT_FALSE(tokens_equal(t, ""));
  EXPECT_FALSE(tokens_equal("", ""));  // no token configured never matches
  for (std::size_t i = 0; i < t.size(); ++i) {
    std::string u = t;
    u[i] = u[i] == 'x' ? 'y' : 'x';
    EXPECT_FALSE(tokens_equal(t, u)) << i;
  }
  // A NUL inside does not end the comparison early.
  std::string nul = t;
  nul[3] = '\0';
  EXPECT_FALSE(tokens_equal(t, nul));
}

TEST(Token, ComesFromTheQueryTheBearerHeaderOrTheCookie) {
  EXPECT_EQ(token_from_target("/ws?token=abc123"), "abc123");
  EXPECT_EQ(token_from_target("/ws?x=1&token=a%2Db&y=2"), "a-b");
  EXPECT_EQ(token_from_target("/ws?tokens=abc"), std::nullopt);
  EXPECT_EQ(token_from_target("/ws?token"), std::nullopt);
  EXPECT_EQ(token_from_target("/ws?token=%zz"), std::nullopt);
  EXPECT_EQ(token_from_target("/ws"), std::nullopt);
  EXPECT_EQ(token_from_authorization("Bearer abc123"), "abc123");
  EXPECT_EQ(token_from_authorization("bearer   abc123  "), "abc123");
  EXPECT_EQ(token_from_authorization("Basic abc123"), std::nullopt);
  EXPECT_EQ(token_from_authorization("Bearer"), std::nullopt);
  EXPECT_EQ(token_from_authorization("Bearerabc"), std::nullopt);
  EXPECT_EQ(token_from_cookie("a=1; armrehab_token=xyz; b=2"), "xyz");
  EXPECT_EQ(token_from_cookie("armrehab_tokenx=xyz"), std::nullopt);
}

TEST(Token, FileMustBePrivateAndHoldAValidToken) {
  TempDir dir;
  const fs::path p = dir.path() / "token";
  write_file(p, "  0123456789abcdefXYZ \n second line ignored\n");
  ::chmod(p.c_str(), 0600);
  EXPECT_EQ(read_token_file(p.string()), "0123456789abcdefXYZ");
  ::chmod(p.c_str(), 0644);
  try {
    read_token_file(p.string());
    FAIL() << "a world-readable token file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
  }
  ::chmod(p.c_str(), 0600);
  write_file(p, "short\n");
  EXPECT_THROW(read_token_file(p.string()), std::runtime_error);
  EXPECT_THROW(read_token_file((dir.path() / "missing").string()), std::runtime_error);
}

TEST(Url, PercentDecodingRefusesMalformedEscapesAndNul) {
  EXPECT_EQ(percent_decode("a%20b", false), "a b");
  EXPECT_EQ(percent_decode("a+b", true), "a b");
  EXPECT_EQ(percent_decode("a+b", false), "a+b");
  EXPECT_EQ(percent_decode("%2", false), std::nullopt);
  EXPECT_EQ(percent_decode("%", false), std::nullopt);
  EXPECT_EQ(percent_decode("%g0", false), std::nullopt);
  EXPECT_EQ(percent_decode("a%00b", false), std::nullopt);
  const Target t = split_target("/a/b?x=1#frag");
  EXPECT_EQ(t.path, "/a/b");
  EXPECT_EQ(t.query, "x=1");
}

TEST(TokenBucket, AllowsTheBurstThenRefillsAtTheRate) {
  using Clock = TokenBucket::Clock;
  const Clock::time_point t0 = Clock::now();
  TokenBucket b(RateLimit{5, 10}, t0);
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(b.try_take(t0)) << k;
  EXPECT_FALSE(b.try_take(t0));
  // 10 per second: one token after 100 ms, not before.
  EXPECT_FALSE(b.try_take(t0 + std::chrono::milliseconds(99)));
  EXPECT_TRUE(b.try_take(t0 + std::chrono::milliseconds(101)));
  EXPECT_FALSE(b.try_take(t0 + std::chrono::milliseconds(101)));
  // Never more than the burst, however long the pause.
  EXPECT_DOUBLE_EQ(b.tokens(t0 + std::chrono::hours(1)), 5.0);
  EXPECT_THROW(TokenBucket(RateLimit{0.5, 1}), std::invalid_argument);
  EXPECT_THROW(TokenBucket(RateLimit{5, 0}), std::invalid_argument);
}

TEST(StaticFiles, ServesFilesUnderTheRootWithTheirMimeType) {
  TempDir dir;
  write_file(dir.path() / "index.html", "<html></html>");
  write_file(dir.path() / "js" / "app.mjs", "export {}");
  write_file(dir.path() / "node_modules" / "lib" / "lib.js", "x");
  write_file(dir.path() / "style.css", "body{}");
  write_file(dir.path() / "sub" / "index.html", "sub");
  StaticLookup r = resolve_static(dir.path(), "/");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.file.filename(), "index.html");
  EXPECT_EQ(r.mime, "text/html; charset=utf-8");
  r = resolve_static(dir.path(), "/js/app.mjs");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.mime, "text/javascript; charset=utf-8");
  EXPECT_EQ(resolve_static(dir.path(), "/node_modules/lib/lib.js").mime, "text/javascript; charset=utf-8");
  EXPECT_EQ(resolve_static(dir.path(), "/style.css").mime, "text/css; charset=utf-8");
  EXPECT_EQ(resolve_static(dir.path(), "/sub/").status, 200);
  EXPECT_EQ(resolve_static(dir.path(), "/sub").status, 301);
  EXPECT_EQ(resolve_static(dir.path(), "/missing.js").status, 404);
  EXPECT_EQ(mime_type("a.WASM"), "application/wasm");
  EXPECT_EQ(mime_type("model.xml"), "application/xml");
  EXPECT_EQ(mime_type("noext"), "application/octet-stream");
}

TEST(StaticFiles, RefusesEveryWayOutOfTheRoot) {
  TempDir dir;
  write_file(dir.path() / "web" / "index.html", "in");
  write_file(dir.path() / "secret.txt", "out");
  write_file(dir.path() / "web" / ".env", "hidden");
  const fs::path web = dir.path() / "web";
  fs::create_symlink(dir.path() / "secret.txt", web / "link.txt");
  fs::create_directory_symlink(dir.path(), web / "up");
  EXPECT_EQ(resolve_static(web, "/../secret.txt").status, 400);
  EXPECT_EQ(resolve_static(web, "/%2e%2e/secret.txt").status, 400);
  EXPECT_EQ(resolve_static(web, "/%2E%2E%2Fsecret.txt").status, 400);
  EXPECT_EQ(resolve_static(web, "/./index.html").status, 400);
  EXPECT_EQ(resolve_static(web, "/..%5csecret.txt").status, 400);
  EXPECT_EQ(resolve_static(web, "/index.html%00.js").status, 400);
  EXPECT_EQ(resolve_static(web, "/%zz").status, 400);
  EXPECT_EQ(resolve_static(web, "index.html").status, 400);
  EXPECT_EQ(resolve_static(web, "/.env").status, 404);
  EXPECT_EQ(resolve_static(web, "/link.txt").status, 403);
  EXPECT_EQ(resolve_static(web, "/up/secret.txt").status, 403);
  EXPECT_EQ(resolve_static(web, "//index.html").status, 200);
}

}  // namespace
}  // namespace armrehab::server
