// tests/unit/progress_test.cpp: progress lines say an ETA only when it means something, and a
// phase note stays silent for phases under a second.
#include "renderer/util/progress.h"

#include <gtest/gtest.h>

#include <thread>

namespace relief {
namespace {

TEST(Progress, EtaWaitsForFivePercentAndASecond) {
    // A slow first unit: 0.4 % after 2 s would say 8 min; nothing is said yet.
    EXPECT_EQ(eta_text(2.0, 0.004), "ETA ...");
    EXPECT_EQ(eta_text(0.2, 0.5), "ETA ...");  // fast work: under a second, no estimate
    EXPECT_EQ(eta_text(10.0, 0.5), "ETA " + format_seconds(10.0));
    EXPECT_EQ(eta_text(3.0, 0.25), "ETA " + format_seconds(9.0));
    EXPECT_EQ(eta_text(5.0, 1.0), "ETA 0 s");
}

TEST(Progress, PhaseNotesSpeakOnlyAfterASecond) {
    testing::internal::CaptureStderr();
    { PhaseNote quick("quick phase", false); }
    {
        PhaseNote slow("slow phase", false);
        std::this_thread::sleep_for(std::chrono::milliseconds(1300));
    }
    { PhaseNote quiet("quiet phase", true); }
    const std::string out = testing::internal::GetCapturedStderr();
    EXPECT_EQ(out.find("quick phase"), std::string::npos) << out;
    EXPECT_NE(out.find("slow phase ...\n"), std::string::npos) << out;
    EXPECT_NE(out.find("slow phase: done in 1."), std::string::npos) << out;
    EXPECT_EQ(out.find("quiet phase"), std::string::npos) << out;
}

}  // namespace
}  // namespace relief
