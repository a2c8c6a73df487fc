# expect: 3:15: expected ';' to end the SYSTRANS section, found 'SYSGOAL:'
SYS: x;
SYSTRANS: [] x
SYSGOAL: []<> x;
