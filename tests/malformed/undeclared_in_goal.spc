# expect: 3:29: undeclared variable 'w' in SYSGOAL; declared variables: x
SYS: x;
SYSGOAL: []<> x & []<> (x | w);
