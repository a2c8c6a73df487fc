# expect: 3:15: more than one '<>' goal (the first is at line 3, column
SYS: x;
SYSGOAL: <> x & <> !x;
