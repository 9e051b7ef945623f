<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE scenario [
  <!ENTITY big "0 1 2 3 4 5 6 7 8 9">
]>
<scenario format="1" name="doctype-entity">
  <sampling samples="4"/>
  <param name="user.level"><choice values="&big;"/></param>
</scenario>
