// renderer/util/image_end.h: whether a PNG or JPEG file was cut off, from its bytes.
//
// Neither format's usual path reports it: OIIO's PNG writer returns success when libpng's
// writes fail (a full disk), and libjpeg only warns about a file that ends early and fills the
// rest with grey. Decoding to find out would make libpng print its own complaint, so the end
// marker is looked for on the bytes: a JPEG's EOI (FF D9), a PNG's IEND chunk, within the last
// 4 KiB (trailing bytes after them are tolerated, as decoders do). A PNG that is read is also
// walked chunk by chunk with each chunk's CRC checked, so that a damaged chunk is reported
// before libpng sees it.
#pragma once

#include <string>

namespace relief {

/// "png" or "jpeg" (OIIO's format names) when the file starts like one, else "".
std::string png_or_jpeg(const std::string& path);

/// True when a file of `format` ("png" or "jpeg") lacks its end marker (an unreadable or empty
/// one included); false for any other format.
bool image_cut_off(const std::string& path, const std::string& format);

/// Why a PNG file cannot be decoded whole, from its bytes: "cut off" (a chunk runs past the
/// end, or no IEND), or the first chunk whose CRC does not match its bytes; "" when every chunk
/// up to IEND is whole. (A chunk with a valid CRC can still hold a bad zlib stream.)
std::string png_damage(const std::string& path);

/// InputError naming `path` when it is a PNG that png_damage finds cut off or damaged, or a
/// JPEG that is cut off; checked before decoding, so that libpng does not print its own
/// complaint beside Relief's message.
void check_not_cut_off(const std::string& path);

}  // namespace relief
