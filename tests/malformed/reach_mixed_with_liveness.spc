# expect: 3:17: '<>' and '[]<>' goals mixed in SYSGOAL (the other kind is
SYS: x;
SYSGOAL: []<> x & <> !x;
