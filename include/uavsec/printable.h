#ifndef UAVSEC_PRINTABLE_H_
#define UAVSEC_PRINTABLE_H_

// User-supplied text (file names, INI values, strings read from files) made safe to print: bytes
// that cannot be shown are written as \xNN (two lowercase hex digits).

#include <string>
#include <string_view>

namespace uavsec::text {

// For a message or a line of output: control bytes (C0 with tab and newline, DEL, and the C1
// range U+0080..U+009F) and bytes that are not part of valid UTF-8 as \xNN; the result is one line
// of valid UTF-8 with nothing a terminal acts on. Backslashes are kept, so that a message built
// from messages (an error wrapping another's what()) is not escaped twice: applying it again
// changes nothing. The price: a name that itself holds the characters "\x41" reads like an escape.
std::string Printable(std::string_view s);

// For a string put into JSON, which escapes control characters itself (exactly) but cannot hold
// invalid UTF-8 (nlohmann's dump() throws on it): only the bytes that are not part of valid UTF-8
// as \xNN.
std::string ValidUtf8(std::string_view s);

}  // namespace uavsec::text

#endif  // UAVSEC_PRINTABLE_H_
