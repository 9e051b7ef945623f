<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="duplicate-param">
  <sampling samples="4"/>
  <param name="user.dirt.amount"><uniform min="0" max="1"/></param>
  <param name="user.blur"><fixed value="1"/></param>
  <param name="user.dirt.amount"><fixed value="0.5"/></param>
</scenario>
