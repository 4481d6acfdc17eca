#include "hdgltf/schema/token.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

using hdgltf::Token;

TEST(Token, EqualStringsAreTheSameToken) {
  Token a("surface"), b(std::string("surf") + "ace");
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.Hash(), b.Hash());
  EXPECT_EQ(a.GetString(), "surface");
}

TEST(Token, DifferentStringsDiffer) { EXPECT_NE(Token("a"), Token("b")); }

TEST(Token, EmptyTokenIsEmpty) {
  Token e;
  EXPECT_TRUE(e.IsEmpty());
  EXPECT_EQ(e, Token(""));
  EXPECT_EQ(e.GetString(), "");
  EXPECT_FALSE(Token("x").IsEmpty());
}

TEST(Token, OrderIsLexicographic) {
  EXPECT_LT(Token("alpha"), Token("beta"));
  EXPECT_FALSE(Token("beta") < Token("alpha"));
}

TEST(Token, InterningFromManyThreadsYieldsOneToken) {
  std::vector<std::thread> threads;
  std::vector<Token> results(8);
  for (int i = 0; i < 8; ++i) {
    threads.emplace_back([&, i] {
      for (int k = 0; k < 1000; ++k) Token("t" + std::to_string(k));
      results[i] = Token("shared_token_name");
    });
  }
  for (auto& t : threads) t.join();
  for (const Token& t : results) EXPECT_EQ(t, results[0]);
}

TEST(Token, TokensSurviveTheTableGrowingAndReserving) {
  const Token early("token_before_growth");
  const std::string* rep = &early.GetString();
  const std::size_t before = Token::InternedCount();
  Token::ReserveInterned(50000);
  EXPECT_EQ(Token::InternedCount(), before);  // room, not tokens
  for (int k = 0; k < 60000; ++k) Token("growth_" + std::to_string(k));
  EXPECT_EQ(Token::InternedCount() - before, 60000u);
  EXPECT_EQ(Token("token_before_growth"), early);
  EXPECT_EQ(&Token("token_before_growth").GetString(), rep);
  EXPECT_EQ(Token("growth_12345").GetString(), "growth_12345");
  EXPECT_EQ(Token::InternedCount() - before, 60000u);
}
