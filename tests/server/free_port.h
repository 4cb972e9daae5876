// A loopback TCP port nobody listens on right now (for servers the tests start).
#pragma once

namespace tp::test {

int free_port();

}  // namespace tp::test
