# expect: 4:10: more than one '<>' goal (the first is at line 3, column
SYS: x;
SYSGOAL: <> x;
SYSGOAL: <> !x;
