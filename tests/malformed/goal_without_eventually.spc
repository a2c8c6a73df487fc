# expect: 3:13: expected '<>' after '[]' (goals are written '[]<> f'),
SYS: x;
SYSGOAL: [] x;
