// fuzz/fuzz_compare_unit.cpp: the compare unit reader (renderer/compare/compare.cpp's
// check_compare_unit, which a resumed `relief compare` runs on every unit it would reuse) on
// any bytes as the unit's EXR, beside a whole PNG preview.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/fuzz_common.h"
#include "renderer/compare/compare.h"
#include "renderer/film/film.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string png = [] {
        const std::string p = (relief::fuzz::scratch() / "unit.png").string();
        const std::vector<unsigned char> grey(4 * 4 * 3, 128);
        relief::write_rgb8_image(p, 4, 4, grey.data());
        return p;
    }();
    const std::string exr = relief::fuzz::write_input("unit.exr", data, size);
    // Never throws: a damaged unit is a reason, and the unit is rendered again.
    (void)relief::check_compare_unit(exr, png);
    return 0;
}
