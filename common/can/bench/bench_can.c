/* SPDX-License-Identifier: Apache-2.0 */
/* stub */
int main(void)
{
  return 0;
}
