# expect: 3:20: undeclared variable 'z' in SYSTRANS; declared variables: x
SYS: x;
SYSTRANS: [] (x -> z');
