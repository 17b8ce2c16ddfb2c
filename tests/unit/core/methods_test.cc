// The registry of methods (core/methods.h): one entry per name, unknown names refused with the list, the comparison
// and teacher lists derived from the entries' facts.
#include "sratrl/core/methods.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "sratrl/core/check.h"

namespace sratrl {
namespace {

TEST(MethodRegistry, NamesAndIdsAreUniqueAndRoundTrip) {
  std::set<std::string> names;
  std::set<Method> ids;
  for (const MethodInfo& m : Methods()) {
    EXPECT_TRUE(names.insert(std::string(m.name)).second) << m.name;
    EXPECT_TRUE(ids.insert(m.id).second) << m.name;
    EXPECT_EQ(&MethodNamed(m.name), &m);
    EXPECT_EQ(&Info(m.id), &m);
    EXPECT_FALSE(m.label.empty());
    EXPECT_FALSE(m.summary.empty());
  }
  EXPECT_EQ(MethodNames().size(), Methods().size());
}

TEST(MethodRegistry, AnUnknownNameIsRefusedWithTheKnownOnes) {
  EXPECT_EQ(FindMethod("dqn"), nullptr);
  try {
    (void)MethodNamed("dqn");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown method 'dqn'"), std::string::npos) << what;
    for (const std::string& n : MethodNames()) EXPECT_NE(what.find(n), std::string::npos) << what;
  }
}

TEST(MethodRegistry, ThePaperTableIIRowsAreTheComparedMethodsInItsOrder) {
  EXPECT_EQ(ComparedMethodNames(), (std::vector<std::string>{"sratrl", "sac-lag", "ppo-lag", "egpo", "ft"}));
}

TEST(MethodRegistry, ATeacherIsAnOffPolicyMethodThatNeedsNoTeacher) {
  EXPECT_EQ(TeacherMethodNames(), (std::vector<std::string>{"sac-lag", "sac"}));
  for (const MethodInfo& m : Methods()) {
    EXPECT_TRUE(!m.needs_teacher || m.trainer == TrainerKind::kOffPolicy) << m.name;
    EXPECT_TRUE(m.guidance == Guidance::kNone || m.needs_teacher) << m.name;
    EXPECT_TRUE(!m.teacher_checkpoint || m.needs_teacher) << m.name;
  }
}

}  // namespace
}  // namespace sratrl
